//! Procedural floor plans (`docs/ARCHITECTURE.md`, "Conventions" and "The task"): rectangular rooms behind walls with real thickness,
//! doors that join every room, floors and ceilings finished per room kind, and solid furniture.
//!
//! Generation is a pure function of `(seed, preset)`: one [`ChaCha8Rng`] seeded from both draws
//! every choice, so the same seed gives the same mesh bytes. Walls and door centres lie on the
//! preset's navigation grid lines (multiples of [`Preset::grid_spacing_m`]), so the navigation
//! graph at that spacing always passes through every door.

mod catalogue;
mod floorplan;
mod furniture;
mod rooms;

use super::{Preset, Room, Scene, SceneSource};
use crate::error::{Error, Result};
use crate::geometry::{MaterialKind, TriangleMesh};
use crate::math::Vec3;
use floorplan::{Cell, FloorPlan, PlanParams};
use furniture::{Rect, RoomSpace};
use rand::{RngExt, SeedableRng};
use rand_chacha::ChaCha8Rng;

/// Height of door openings in metres (a lintel fills the wall above).
pub const DOOR_HEIGHT_M: f32 = 2.1;
/// Thickness of exterior walls in metres.
pub const EXTERIOR_WALL_M: f32 = 0.2;
/// Walls stop this far (metres) below the ceiling, which covers them: a wall top is then never
/// mistaken for open floor by a downward probe (no coplanar wall-top/ceiling faces).
const WALL_TOP_GAP_M: f32 = 0.002;

/// A door opening of a generated floor plan.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Doorway {
    /// Floor point at the centre of the opening (on the wall's centre plane), metres.
    pub center: Vec3,
    /// Clear width of the opening in metres.
    pub width_m: f32,
    /// Clear height of the opening in metres.
    pub height_m: f32,
    /// World axis of the wall's normal (0: the wall is a plane of constant x, 2: constant z).
    pub wall_normal_axis: usize,
    /// The two rooms it joins (indices into [`Scene::rooms`]).
    pub rooms: [usize; 2],
}

/// What a preset's homes look like.
struct PresetRules {
    rooms: [usize; 2],
    /// Total floor area range in m² (inside the walls).
    area_m2: [f32; 2],
    /// Gross area drawn per room in m².
    room_area_m2: [f32; 2],
    /// Smallest room side in metres.
    min_room_m: f32,
    hallway_probability: f64,
    extra_door_probability: f64,
}

impl PresetRules {
    fn of(preset: Preset) -> PresetRules {
        match preset {
            Preset::Replica => PresetRules {
                rooms: [1, 6],
                area_m2: [10.0, 150.0],
                room_area_m2: [9.0, 24.0],
                min_room_m: 2.0,
                hallway_probability: 0.0,
                extra_door_probability: 0.3,
            },
            Preset::Mp3d => PresetRules {
                rooms: [4, 30],
                area_m2: [50.0, 1500.0],
                room_area_m2: [12.0, 45.0],
                min_room_m: 3.0,
                hallway_probability: 0.6,
                extra_door_probability: 0.25,
            },
        }
    }
}

/// The generator's RNG for `(seed, preset)`.
fn rng_for(seed: u64, preset: Preset) -> ChaCha8Rng {
    let mut key = [0u8; 32];
    key[..8].copy_from_slice(&seed.to_le_bytes());
    key[8] = match preset {
        Preset::Replica => 1,
        Preset::Mp3d => 2,
    };
    key[16..28].copy_from_slice(b"avsim-scene1");
    ChaCha8Rng::from_seed(key)
}

/// The scene-wide choices that are not part of the plan, metres.
struct Dimensions {
    spacing_m: f32,
    interior_wall_m: f32,
    ceiling_m: f32,
}

impl Dimensions {
    /// Half thickness of the wall on the side of `cell` at `coord[axis] = line`.
    fn half_wall(&self, line: i32, footprint: [i32; 2], axis: usize) -> f32 {
        if line == 0 || line == footprint[axis] {
            0.5 * EXTERIOR_WALL_M
        } else {
            0.5 * self.interior_wall_m
        }
    }

    /// Free floor of a cell inside its walls.
    fn room_rect(&self, cell: &Cell, footprint: [i32; 2]) -> Rect {
        let s = self.spacing_m;
        let mut r = Rect { min: [0.0; 2], max: [0.0; 2] };
        for axis in 0..2 {
            r.min[axis] = cell.min[axis] as f32 * s + self.half_wall(cell.min[axis], footprint, axis);
            r.max[axis] = cell.max[axis] as f32 * s - self.half_wall(cell.max[axis], footprint, axis);
        }
        r
    }
}

fn round_to(x: f32, step: f32) -> f32 {
    (x / step).round() * step
}

/// Draws a plan until one satisfies the preset (room count, connectivity, floor area).
fn draw_plan(rng: &mut ChaCha8Rng, rules: &PresetRules, dims: &Dimensions) -> Result<(FloorPlan, [i32; 2])> {
    let s = dims.spacing_m;
    let min_room = (rules.min_room_m / s).round() as i32;
    let door_margin = ((0.6 + 0.15) / s).ceil() as i32;
    for _ in 0..256 {
        let rooms = rng.random_range(rules.rooms[0]..=rules.rooms[1]);
        let per_room: f32 = rng.random_range(rules.room_area_m2[0]..=rules.room_area_m2[1]);
        let gross = (rooms as f32 * per_room).clamp(rules.area_m2[0] * 1.2, rules.area_m2[1]);
        let aspect: f32 = rng.random_range(1.0..=1.8);
        let w = ((gross * aspect).sqrt() / s).round().max(min_room as f32) as i32;
        let d = (gross / (w as f32 * s) / s).round().max(min_room as f32) as i32;
        let footprint = if rng.random_bool(0.5) { [w, d] } else { [d, w] };
        let hallway = (rooms >= 6 && rng.random_bool(rules.hallway_probability)).then_some((2.0 / s).round() as i32);
        let params = PlanParams {
            footprint,
            rooms,
            min_room,
            door_margin,
            door_width_m: [0.9, 1.2],
            hallway_width: hallway,
            extra_door_probability: rules.extra_door_probability,
        };
        let plan = floorplan::subdivide(rng, &params);
        let n = plan.cells.len();
        if n < rules.rooms[0] || n > rules.rooms[1] || !floorplan::rooms_connected(&plan) {
            continue;
        }
        let area: f32 = plan
            .cells
            .iter()
            .map(|c| {
                let r = dims.room_rect(c, footprint);
                (r.max[0] - r.min[0]) * (r.max[1] - r.min[1])
            })
            .sum();
        if (rules.area_m2[0]..=rules.area_m2[1]).contains(&area) {
            return Ok((plan, footprint));
        }
    }
    Err(Error::State("the floor-plan generator found no valid plan in 256 draws".into()))
}

/// Material table of a mesh under construction, one entry per kind used.
struct Materials([Option<u16>; MaterialKind::ALL.len()]);

impl Materials {
    fn id(&mut self, mesh: &mut TriangleMesh, kind: MaterialKind) -> u16 {
        let slot = MaterialKind::ALL.iter().position(|&k| k == kind).unwrap_or(0);
        *self.0[slot].get_or_insert_with(|| mesh.add_material(kind.material()))
    }
}

/// A box without its bottom face when it stands on the floor (never seen, and it would coincide
/// with the floor).
fn push_block(mesh: &mut TriangleMesh, min: Vec3, max: Vec3, material: u16) {
    if min.y > 0.0 {
        mesh.push_box(min, max, material);
        return;
    }
    let (x0, y0, z0, x1, y1, z1) = (min.x, min.y, min.z, max.x, max.y, max.z);
    let v = Vec3::new;
    mesh.push_quad(v(x0, y0, z1), v(x1, y0, z1), v(x1, y1, z1), v(x0, y1, z1), material); // +z
    mesh.push_quad(v(x1, y0, z0), v(x0, y0, z0), v(x0, y1, z0), v(x1, y1, z0), material); // -z
    mesh.push_quad(v(x1, y0, z1), v(x1, y0, z0), v(x1, y1, z0), v(x1, y1, z1), material); // +x
    mesh.push_quad(v(x0, y0, z0), v(x0, y0, z1), v(x0, y1, z1), v(x0, y1, z0), material); // -x
    mesh.push_quad(v(x0, y1, z1), v(x1, y1, z1), v(x1, y1, z0), v(x0, y1, z0), material);
    // +y
}

/// A box spanning `[a, b]` along the wall and `line ± half` across it, `y` from `y0` to `y1`.
fn wall_box(axis: usize, line_m: f32, half: f32, a: f32, b: f32, y0: f32, y1: f32) -> (Vec3, Vec3) {
    if axis == 0 {
        (Vec3::new(line_m - half, y0, a), Vec3::new(line_m + half, y1, b))
    } else {
        (Vec3::new(a, y0, line_m - half), Vec3::new(b, y1, line_m + half))
    }
}

/// Generates the scene for `(seed, preset)` and lists its doors.
pub fn procedural_layout(seed: u64, preset: Preset) -> Result<(Scene, Vec<Doorway>)> {
    let rules = PresetRules::of(preset);
    let mut rng = rng_for(seed, preset);
    let dims = Dimensions {
        spacing_m: preset.grid_spacing_m(),
        interior_wall_m: round_to(rng.random_range(0.10..=0.15), 0.01),
        ceiling_m: round_to(rng.random_range(2.4..=3.0), 0.05),
    };
    let (plan, footprint) = draw_plan(&mut rng, &rules, &dims)?;
    let kinds = rooms::assign_kinds(&mut rng, &plan);
    let interior_wall = if rng.random_bool(0.5) { MaterialKind::Plaster } else { MaterialKind::PaintedGypsum };
    let exterior_wall =
        [MaterialKind::Plaster, MaterialKind::Brick, MaterialKind::Concrete][rng.random_range(0..3usize)];

    let s = dims.spacing_m;
    let h = dims.ceiling_m;
    let mut mesh = TriangleMesh::default();
    let mut materials = Materials([None; MaterialKind::ALL.len()]);
    let v = Vec3::new;

    // Floors span whole cells (to the wall centre lines), so door thresholds have floor; ceilings
    // also cover the outer half of exterior walls.
    let mut rooms = Vec::with_capacity(plan.cells.len());
    let out = 0.5 * EXTERIOR_WALL_M;
    for (cell, &kind) in plan.cells.iter().zip(&kinds) {
        let finish = rooms::finish(kind);
        let (x0, z0) = (cell.min[0] as f32 * s, cell.min[1] as f32 * s);
        let (x1, z1) = (cell.max[0] as f32 * s, cell.max[1] as f32 * s);
        let floor = materials.id(&mut mesh, finish.floor);
        mesh.push_quad(v(x0, 0.0, z0), v(x0, 0.0, z1), v(x1, 0.0, z1), v(x1, 0.0, z0), floor);
        let ceiling = materials.id(&mut mesh, finish.ceiling);
        let grow =
            |line: i32, axis: usize, sign: f32| if line == 0 || line == footprint[axis] { sign * out } else { 0.0 };
        let (cx0, cz0) = (x0 + grow(cell.min[0], 0, -1.0), z0 + grow(cell.min[1], 1, -1.0));
        let (cx1, cz1) = (x1 + grow(cell.max[0], 0, 1.0), z1 + grow(cell.max[1], 1, 1.0));
        mesh.push_quad(v(cx0, h, cz0), v(cx1, h, cz0), v(cx1, h, cz1), v(cx0, h, cz1), ceiling);
        let r = dims.room_rect(cell, footprint);
        rooms.push(Room { kind, min_xz: r.min, max_xz: r.max, floor_y: 0.0, ceiling_height_m: h });
    }

    // Walls, cut by their doors, with lintels above the openings.
    for wall in &plan.walls {
        let half = if wall.exterior { 0.5 * EXTERIOR_WALL_M } else { 0.5 * dims.interior_wall_m };
        let extend = if wall.exterior { 0.5 * EXTERIOR_WALL_M } else { 0.0 };
        let material = materials.id(&mut mesh, if wall.exterior { exterior_wall } else { interior_wall });
        let mut gaps: Vec<(f32, f32)> = plan
            .doors
            .iter()
            .filter(|d| d.axis == wall.axis && d.line == wall.line && wall.lo < d.center && d.center < wall.hi)
            .map(|d| (d.center as f32 * s - 0.5 * d.width_m, d.center as f32 * s + 0.5 * d.width_m))
            .collect();
        gaps.sort_by(|a, b| a.0.total_cmp(&b.0));
        let line_m = wall.line as f32 * s;
        let top = h - WALL_TOP_GAP_M;
        let mut start = wall.lo as f32 * s - extend;
        for &(g0, g1) in &gaps {
            let (a, b) = wall_box(wall.axis, line_m, half, start, g0, 0.0, top);
            push_block(&mut mesh, a, b, material);
            let (a, b) = wall_box(wall.axis, line_m, half, g0, g1, DOOR_HEIGHT_M, top);
            push_block(&mut mesh, a, b, material);
            start = g1;
        }
        let (a, b) = wall_box(wall.axis, line_m, half, start, wall.hi as f32 * s + extend, 0.0, top);
        push_block(&mut mesh, a, b, material);
    }

    // Furniture, room by room.
    let keep_depth = (s + 0.3).max(0.9);
    for (index, (cell, &kind)) in plan.cells.iter().zip(&kinds).enumerate() {
        let rect = dims.room_rect(cell, footprint);
        let mut keep_clear = Vec::new();
        let mut door_lattice = Vec::new();
        let ni = (cell.size(0) - 1).max(0) as usize;
        let nj = (cell.size(1) - 1).max(0) as usize;
        for door in plan.doors.iter().filter(|d| d.rooms.contains(&index)) {
            let other = 1 - door.axis;
            let c = door.center as f32 * s;
            let half = 0.5 * door.width_m + 0.1;
            let mut k = Rect { min: [0.0; 2], max: [0.0; 2] };
            k.min[other] = c - half;
            k.max[other] = c + half;
            // The room lies on the positive side of the wall if the wall is its min edge.
            let positive = cell.min[door.axis] == door.line;
            let (face, node_line) =
                if positive { (rect.min[door.axis], door.line + 1) } else { (rect.max[door.axis], door.line - 1) };
            k.min[door.axis] = if positive { face } else { face - keep_depth };
            k.max[door.axis] = if positive { face + keep_depth } else { face };
            keep_clear.push(k);
            let mut lattice = [0i32; 2];
            lattice[door.axis] = node_line - (cell.min[door.axis] + 1);
            lattice[other] = door.center - (cell.min[other] + 1);
            door_lattice.push(lattice[1] as usize * ni + lattice[0] as usize);
        }
        let space = RoomSpace {
            rect,
            ceiling_m: h,
            keep_clear,
            lattice_origin: [(cell.min[0] + 1) as f32 * s, (cell.min[1] + 1) as f32 * s],
            lattice_dims: [ni, nj],
            spacing_m: s,
            door_nodes: door_lattice,
        };
        for piece in furniture::furnish(&mut rng, kind, &space) {
            let material = materials.id(&mut mesh, piece.material);
            push_block(&mut mesh, piece.min, piece.max, material);
        }
    }

    let doors = plan
        .doors
        .iter()
        .map(|d| {
            let (line_m, along_m) = (d.line as f32 * s, d.center as f32 * s);
            let center = if d.axis == 0 { v(line_m, 0.0, along_m) } else { v(along_m, 0.0, line_m) };
            Doorway {
                center,
                width_m: d.width_m,
                height_m: DOOR_HEIGHT_M,
                wall_normal_axis: if d.axis == 0 { 0 } else { 2 },
                rooms: d.rooms,
            }
        })
        .collect();
    let scene = Scene::from_mesh(mesh, SceneSource::Procedural { seed, preset }, rooms)?;
    Ok((scene, doors))
}

impl Scene {
    /// A procedural home for `(seed, preset)`: `replica` 1–6 rooms over 10–150 m², `mp3d`
    /// 4–30 rooms (with hallways) over 50–1500 m²; walls 0.10–0.15 m thick inside and
    /// [`EXTERIOR_WALL_M`] outside, doors 0.9–1.2 m wide and [`DOOR_HEIGHT_M`] high, ceilings
    /// 2.4–3.0 m, furniture per room kind. Deterministic: the same arguments give the same mesh.
    pub fn procedural(seed: u64, preset: Preset) -> Result<Scene> {
        procedural_layout(seed, preset).map(|(scene, _)| scene)
    }
}
