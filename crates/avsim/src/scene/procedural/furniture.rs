//! Furniture: a catalogue of pieces made of a few solid boxes, and their placement against walls
//! (or free-standing) so that doors stay clear and the room's walkable floor stays connected.
//!
//! Placement is checked on the room's own navigation lattice (the nodes the navigation graph will
//! sample, at the preset's spacing): every lattice node whose body disc is clear must stay joined
//! to the room's doors by clear edges, and the node just inside each door must stay clear.

use super::catalogue::{items_for, LocalBox, Placement};
use crate::geometry::MaterialKind;
use crate::math::Vec3;
use crate::scene::RoomKind;
use rand::RngExt;
use rand_chacha::ChaCha8Rng;
use std::collections::VecDeque;

/// Clearance in metres kept between furniture and lattice nodes / edges: the agent radius
/// (0.2 m) plus a margin, so the navigation graph agrees with the placement check.
const BODY_CLEARANCE_M: f32 = 0.26;
/// Gap in metres between two pieces of furniture.
const FURNITURE_GAP_M: f32 = 0.05;
/// Placement attempts per catalogue item.
const ATTEMPTS: usize = 16;

/// An axis-aligned rectangle in the x/z plane, metres.
#[derive(Clone, Copy, Debug, PartialEq)]
pub(crate) struct Rect {
    pub min: [f32; 2],
    pub max: [f32; 2],
}

impl Rect {
    fn overlaps(&self, o: &Rect, gap: f32) -> bool {
        self.min[0] < o.max[0] + gap
            && o.min[0] < self.max[0] + gap
            && self.min[1] < o.max[1] + gap
            && o.min[1] < self.max[1] + gap
    }

    /// Distance in metres from the segment `a → b` (axis-aligned) to the rectangle.
    fn distance_to_segment(&self, a: [f32; 2], b: [f32; 2]) -> f32 {
        let gap = |lo: f32, hi: f32, rmin: f32, rmax: f32| (rmin - hi).max(lo - rmax).max(0.0);
        let dx = gap(a[0].min(b[0]), a[0].max(b[0]), self.min[0], self.max[0]);
        let dz = gap(a[1].min(b[1]), a[1].max(b[1]), self.min[1], self.max[1]);
        (dx * dx + dz * dz).sqrt()
    }
}

/// One solid box of furniture in world coordinates (metres) and its material.
#[derive(Clone, Copy, Debug, PartialEq)]
pub(crate) struct Piece {
    pub min: Vec3,
    pub max: Vec3,
    pub material: MaterialKind,
}

/// A room as the furniture planner sees it (metres).
pub(crate) struct RoomSpace {
    /// Free floor inside the walls.
    pub rect: Rect,
    pub ceiling_m: f32,
    /// Areas in front of doors that stay empty.
    pub keep_clear: Vec<Rect>,
    /// Navigation lattice nodes inside the room, `ni × nj`, row-major by z.
    pub lattice_origin: [f32; 2],
    pub lattice_dims: [usize; 2],
    pub spacing_m: f32,
    /// Lattice indices (into the row-major lattice) of the nodes just inside each door.
    pub door_nodes: Vec<usize>,
}

impl RoomSpace {
    fn node(&self, index: usize) -> [f32; 2] {
        let [ni, _] = self.lattice_dims;
        [
            self.lattice_origin[0] + (index % ni) as f32 * self.spacing_m,
            self.lattice_origin[1] + (index / ni) as f32 * self.spacing_m,
        ]
    }

    /// Whether, with `blocked` footprints, the clear lattice nodes form one component that holds
    /// every door node and at least half of the room's lattice.
    fn walkable(&self, blocked: &[Rect]) -> bool {
        let [ni, nj] = self.lattice_dims;
        let n = ni * nj;
        if n == 0 {
            return false;
        }
        let clear_node = |i: usize| {
            let p = self.node(i);
            blocked.iter().all(|r| r.distance_to_segment(p, p) > BODY_CLEARANCE_M)
        };
        let clear: Vec<bool> = (0..n).map(clear_node).collect();
        if self.door_nodes.iter().any(|&d| !clear.get(d).copied().unwrap_or(false)) {
            return false;
        }
        let Some(start) = self.door_nodes.first().copied().or_else(|| clear.iter().position(|&c| c)) else {
            return false;
        };
        let mut seen = vec![false; n];
        let mut queue = VecDeque::from([start]);
        seen[start] = true;
        let mut reached = 1;
        while let Some(v) = queue.pop_front() {
            let (i, j) = (v % ni, v / ni);
            let mut next = [None; 4];
            if i > 0 {
                next[0] = Some(v - 1);
            }
            if i + 1 < ni {
                next[1] = Some(v + 1);
            }
            if j > 0 {
                next[2] = Some(v - ni);
            }
            if j + 1 < nj {
                next[3] = Some(v + ni);
            }
            for w in next.into_iter().flatten() {
                if seen[w] || !clear[w] {
                    continue;
                }
                let (a, b) = (self.node(v), self.node(w));
                if blocked.iter().all(|r| r.distance_to_segment(a, b) > BODY_CLEARANCE_M) {
                    seen[w] = true;
                    reached += 1;
                    queue.push_back(w);
                }
            }
        }
        let clear_count = clear.iter().filter(|&&c| c).count();
        reached == clear_count && 2 * clear_count >= n
    }
}

fn round_cm5(x: f32) -> f32 {
    (x * 20.0).round() / 20.0
}

/// Furnishes one room: tries each catalogue item of its kind (twice or three times the list in
/// large rooms) at random wall positions, keeping those that leave doors and the walkable floor
/// intact. Returns the boxes in world coordinates.
pub(crate) fn furnish(rng: &mut ChaCha8Rng, kind: RoomKind, space: &RoomSpace) -> Vec<Piece> {
    let r = space.rect;
    let size = [r.max[0] - r.min[0], r.max[1] - r.min[1]];
    let area = size[0] * size[1];
    let rounds = 1 + (area / 30.0) as usize;
    let mut footprints: Vec<Rect> = Vec::new();
    let mut pieces = Vec::new();
    for _ in 0..rounds.min(3) {
        for item in items_for(kind) {
            for _ in 0..ATTEMPTS {
                let w = round_cm5(rng.random_range(item.width[0]..=item.width[1]));
                let d = round_cm5(rng.random_range(item.depth[0]..=item.depth[1]));
                let Some((frame, footprint)) = propose(rng, item.placement, &r, size, w, d) else { continue };
                if space.keep_clear.iter().any(|k| k.overlaps(&footprint, 0.0))
                    || footprints.iter().any(|f| f.overlaps(&footprint, FURNITURE_GAP_M))
                {
                    continue;
                }
                footprints.push(footprint);
                if !space.walkable(&footprints) {
                    footprints.pop();
                    continue;
                }
                for b in (item.build)(w, d, space.ceiling_m) {
                    pieces.push(frame.place(&b));
                }
                break;
            }
        }
    }
    pieces
}

/// Where an item's frame sits: origin (metres) and which world axes `u` and `v` follow.
struct Frame {
    origin: [f32; 2],
    /// World axis of `u` (0 = x, 1 = z); `v` is the other.
    u_axis: usize,
    /// +1 or −1: direction of `v` along its world axis.
    v_sign: f32,
}

impl Frame {
    fn place(&self, b: &LocalBox) -> Piece {
        let v_axis = 1 - self.u_axis;
        let mut lo = [0.0f32; 2];
        let mut hi = [0.0f32; 2];
        lo[self.u_axis] = self.origin[self.u_axis] + b.u[0];
        hi[self.u_axis] = self.origin[self.u_axis] + b.u[1];
        let (v0, v1) = (self.origin[v_axis] + self.v_sign * b.v[0], self.origin[v_axis] + self.v_sign * b.v[1]);
        lo[v_axis] = v0.min(v1);
        hi[v_axis] = v0.max(v1);
        Piece { min: Vec3::new(lo[0], b.y[0], lo[1]), max: Vec3::new(hi[0], b.y[1], hi[1]), material: b.material }
    }
}

/// A random pose for a `w × d` item in room `r`: against one of the four walls, or free-standing
/// at least 0.7 m from every wall. Returns the frame and the footprint.
fn propose(
    rng: &mut ChaCha8Rng,
    placement: Placement,
    r: &Rect,
    size: [f32; 2],
    w: f32,
    d: f32,
) -> Option<(Frame, Rect)> {
    let side = rng.random_range(0..4usize);
    // Walls 0/1 face ±z (u along x), walls 2/3 face ±x (u along z).
    let u_axis = if side < 2 { 0 } else { 1 };
    let v_axis = 1 - u_axis;
    let (inset, along_margin) = match placement {
        Placement::AgainstWall => (0.0, 0.0),
        Placement::FreeStanding => (0.7, 0.7),
    };
    let free_u = size[u_axis] - w - 2.0 * along_margin;
    let free_v = size[v_axis] - d - 2.0 * inset;
    if free_u < 0.0 || free_v < 0.0 {
        return None;
    }
    let u0 = r.min[u_axis] + along_margin + round_cm5(rng.random_range(0.0..=free_u)).min(free_u);
    let mut origin = [0.0; 2];
    origin[u_axis] = u0;
    let v_sign = if side % 2 == 0 { 1.0 } else { -1.0 };
    let v_base = match placement {
        Placement::AgainstWall => {
            if side % 2 == 0 {
                r.min[v_axis]
            } else {
                r.max[v_axis]
            }
        }
        Placement::FreeStanding => r.min[v_axis] + inset + round_cm5(rng.random_range(0.0..=free_v)).min(free_v),
    };
    let v_sign = if placement == Placement::FreeStanding { 1.0 } else { v_sign };
    origin[v_axis] = v_base;
    let frame = Frame { origin, u_axis, v_sign };
    let corner = frame.place(&LocalBox { u: [0.0, w], v: [0.0, d], y: [0.0, 0.0], material: MaterialKind::Concrete });
    let footprint = Rect { min: [corner.min.x, corner.min.z], max: [corner.max.x, corner.max.z] };
    Some((frame, footprint))
}
