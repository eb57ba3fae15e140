//! Floor plans by recursive subdivision (BSP) of a rectangular footprint into rooms.
//!
//! Everything here is in lattice units (integer multiples of the preset's grid spacing), so walls
//! and door centres sit on navigation grid lines: a door is then always crossed by a grid line and
//! every room stays reachable at the preset's spacing. Each split puts one door on its new wall
//! (joining the two halves, so the rooms form a connected graph); later splits may not cross a wall
//! near an existing door. Extra doors between adjacent rooms then add loops.

use rand::RngExt;
use rand_chacha::ChaCha8Rng;

/// A rectangle `[min, max)` in lattice units, `[x, z]`.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub(crate) struct Cell {
    pub min: [i32; 2],
    pub max: [i32; 2],
}

impl Cell {
    pub fn size(&self, axis: usize) -> i32 {
        self.max[axis] - self.min[axis]
    }

    pub fn area(&self) -> i64 {
        self.size(0) as i64 * self.size(1) as i64
    }
}

/// A wall segment on the line `coord[axis] = line` (so `axis` is the wall's normal), spanning
/// `[lo, hi]` along the other axis, lattice units.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub(crate) struct WallSegment {
    pub axis: usize,
    pub line: i32,
    pub lo: i32,
    pub hi: i32,
    pub exterior: bool,
}

/// A door opening in the wall on `coord[axis] = line`, centred at `center` along the other axis
/// (lattice units), `width_m` wide, joining `rooms[0]` (negative side) and `rooms[1]`.
#[derive(Clone, Copy, Debug, PartialEq)]
pub(crate) struct Door {
    pub axis: usize,
    pub line: i32,
    pub center: i32,
    pub width_m: f32,
    pub rooms: [usize; 2],
}

/// The layout of a floor plan.
#[derive(Clone, Debug)]
pub(crate) struct FloorPlan {
    pub cells: Vec<Cell>,
    /// Whether a cell is a hallway strip.
    pub hallway: Vec<bool>,
    pub walls: Vec<WallSegment>,
    pub doors: Vec<Door>,
}

/// Parameters of a subdivision, lattice units unless named otherwise.
pub(crate) struct PlanParams {
    pub footprint: [i32; 2],
    pub rooms: usize,
    pub min_room: i32,
    /// Door margin: a door centre keeps this many units from its segment's ends, and a crossing
    /// wall keeps this far from a door centre.
    pub door_margin: i32,
    pub door_width_m: [f32; 2],
    pub hallway_width: Option<i32>,
    pub extra_door_probability: f64,
}

struct Leaf {
    cell: Cell,
    splittable: bool,
    hallway: bool,
}

/// Door centre seen before rooms are known: on `line`, at `center` along the other axis.
#[derive(Clone, Copy)]
struct Opening {
    axis: usize,
    line: i32,
    center: i32,
    width_m: f32,
}

fn door_width(rng: &mut ChaCha8Rng, range: [f32; 2]) -> f32 {
    let w: f32 = rng.random_range(range[0]..=range[1]);
    ((w * 20.0).round() / 20.0).clamp(range[0], range[1])
}

/// Split positions of `cell` on the line `coord[axis] = k` that keep both halves at least
/// `min_size` wide and stay `margin` away from doors on the cell's boundary.
fn split_candidates(cell: &Cell, axis: usize, min_size: i32, margin: i32, openings: &[Opening]) -> Vec<i32> {
    let other = 1 - axis;
    (cell.min[axis] + min_size..=cell.max[axis] - min_size)
        .filter(|&k| {
            !openings.iter().any(|o| {
                // A door on a boundary wall parallel to `axis` (its normal is `other`).
                o.axis == other
                    && (o.line == cell.min[other] || o.line == cell.max[other])
                    && (o.center - k).abs() < margin
            })
        })
        .collect()
}

/// Subdivides the footprint into at most `p.rooms` rooms (fewer when no room can be split further;
/// the caller checks the count).
pub(crate) fn subdivide(rng: &mut ChaCha8Rng, p: &PlanParams) -> FloorPlan {
    let [w, d] = p.footprint;
    let footprint = Cell { min: [0, 0], max: [w, d] };
    let mut leaves = vec![Leaf { cell: footprint, splittable: true, hallway: false }];
    let mut walls = vec![
        WallSegment { axis: 1, line: 0, lo: 0, hi: w, exterior: true },
        WallSegment { axis: 1, line: d, lo: 0, hi: w, exterior: true },
        WallSegment { axis: 0, line: 0, lo: 0, hi: d, exterior: true },
        WallSegment { axis: 0, line: w, lo: 0, hi: d, exterior: true },
    ];
    let mut openings: Vec<Opening> = Vec::new();

    // Hallway: a strip along the long axis through the middle, a leaf that is not split again.
    if let Some(hw) = p.hallway_width {
        let short = if w >= d { 1 } else { 0 };
        let size = footprint.size(short);
        if size >= 2 * p.min_room + hw {
            let start = rng.random_range(p.min_room..=size - p.min_room - hw);
            if let Some((a, rest)) = split_at(&footprint, short, start, p, rng, &mut walls, &mut openings) {
                leaves = match split_at(&rest, short, start + hw, p, rng, &mut walls, &mut openings) {
                    Some((hall, b)) => vec![
                        Leaf { cell: a, splittable: true, hallway: false },
                        Leaf { cell: hall, splittable: false, hallway: true },
                        Leaf { cell: b, splittable: true, hallway: false },
                    ],
                    None => vec![
                        Leaf { cell: a, splittable: true, hallway: false },
                        Leaf { cell: rest, splittable: true, hallway: false },
                    ],
                };
            }
        }
    }

    while leaves.len() < p.rooms {
        let max_area = leaves.iter().filter(|l| l.splittable).map(|l| l.cell.area()).max();
        let Some(max_area) = max_area else { break };
        let choices: Vec<usize> =
            (0..leaves.len()).filter(|&i| leaves[i].splittable && 2 * leaves[i].cell.area() >= max_area).collect();
        let index = choices[rng.random_range(0..choices.len())];
        let cell = leaves[index].cell;
        let long = if cell.size(0) == cell.size(1) {
            rng.random_range(0..2usize)
        } else if cell.size(0) > cell.size(1) {
            0
        } else {
            1
        };
        let first = if rng.random_bool(0.85) { long } else { 1 - long };
        let mut split = None;
        for axis in [first, 1 - first] {
            let all = split_candidates(&cell, axis, p.min_room, p.door_margin, &openings);
            if all.is_empty() {
                continue;
            }
            let size = cell.size(axis) as f32;
            let middle: Vec<i32> = all
                .iter()
                .copied()
                .filter(|&k| {
                    let f = (k - cell.min[axis]) as f32 / size;
                    (0.3..=0.7).contains(&f)
                })
                .collect();
            let pool = if middle.is_empty() { &all } else { &middle };
            let k = pool[rng.random_range(0..pool.len())];
            split = split_at(&cell, axis, k, p, rng, &mut walls, &mut openings);
            if split.is_some() {
                break;
            }
        }
        match split {
            Some((a, b)) => {
                leaves[index] = Leaf { cell: a, splittable: true, hallway: false };
                leaves.push(Leaf { cell: b, splittable: true, hallway: false });
            }
            None => leaves[index].splittable = false,
        }
    }

    let cells: Vec<Cell> = leaves.iter().map(|l| l.cell).collect();
    let hallway: Vec<bool> = leaves.iter().map(|l| l.hallway).collect();
    let mut doors: Vec<Door> = openings.iter().filter_map(|o| assign_rooms(o, &cells)).collect();
    add_extra_doors(rng, p, &cells, &hallway, &mut doors);
    FloorPlan { cells, hallway, walls, doors }
}

/// Splits `cell` on `coord[axis] = k`, adding the wall and its door. `None` if the new wall is
/// too short for a door.
fn split_at(
    cell: &Cell,
    axis: usize,
    k: i32,
    p: &PlanParams,
    rng: &mut ChaCha8Rng,
    walls: &mut Vec<WallSegment>,
    openings: &mut Vec<Opening>,
) -> Option<(Cell, Cell)> {
    let other = 1 - axis;
    let (lo, hi) = (cell.min[other], cell.max[other]);
    if hi - lo < 2 * p.door_margin {
        return None;
    }
    let center = rng.random_range(lo + p.door_margin..=hi - p.door_margin);
    let width_m = door_width(rng, p.door_width_m);
    walls.push(WallSegment { axis, line: k, lo, hi, exterior: false });
    openings.push(Opening { axis, line: k, center, width_m });
    let mut a = *cell;
    let mut b = *cell;
    a.max[axis] = k;
    b.min[axis] = k;
    Some((a, b))
}

/// The rooms on both sides of an opening.
fn assign_rooms(o: &Opening, cells: &[Cell]) -> Option<Door> {
    let other = 1 - o.axis;
    let inside = |c: &Cell| c.min[other] < o.center && o.center < c.max[other];
    let neg = cells.iter().position(|c| c.max[o.axis] == o.line && inside(c))?;
    let pos = cells.iter().position(|c| c.min[o.axis] == o.line && inside(c))?;
    Some(Door { axis: o.axis, line: o.line, center: o.center, width_m: o.width_m, rooms: [neg, pos] })
}

/// Adds doors between adjacent rooms that have none, with the plan's probability (always more
/// likely towards a hallway).
fn add_extra_doors(rng: &mut ChaCha8Rng, p: &PlanParams, cells: &[Cell], hallway: &[bool], doors: &mut Vec<Door>) {
    for a in 0..cells.len() {
        for b in 0..cells.len() {
            for axis in 0..2 {
                let (ca, cb) = (cells[a], cells[b]);
                if ca.max[axis] != cb.min[axis] {
                    continue;
                }
                let other = 1 - axis;
                let lo = ca.min[other].max(cb.min[other]);
                let hi = ca.max[other].min(cb.max[other]);
                if hi - lo < 2 * p.door_margin || doors.iter().any(|d| d.rooms == [a, b]) {
                    continue;
                }
                let probability = if hallway[a] || hallway[b] { 0.8 } else { p.extra_door_probability };
                if !rng.random_bool(probability) {
                    continue;
                }
                let center = rng.random_range(lo + p.door_margin..=hi - p.door_margin);
                let width_m = door_width(rng, p.door_width_m);
                doors.push(Door { axis, line: ca.max[axis], center, width_m, rooms: [a, b] });
            }
        }
    }
}

/// Whether the door graph joins every room (union–find over doors).
pub(crate) fn rooms_connected(plan: &FloorPlan) -> bool {
    let n = plan.cells.len();
    let mut parent: Vec<usize> = (0..n).collect();
    fn find(parent: &mut [usize], mut x: usize) -> usize {
        while parent[x] != x {
            parent[x] = parent[parent[x]];
            x = parent[x];
        }
        x
    }
    for d in &plan.doors {
        let (ra, rb) = (find(&mut parent, d.rooms[0]), find(&mut parent, d.rooms[1]));
        parent[ra] = rb;
    }
    let root = find(&mut parent, 0);
    (0..n).all(|i| find(&mut parent, i) == root)
}
