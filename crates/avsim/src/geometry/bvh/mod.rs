//! A bounding volume hierarchy over triangles, built for ray queries.
//!
//! - **Build**: binned surface-area heuristic (12 bins on each axis) into a binary tree of
//!   32-byte nodes, iterative (no recursion), leaves of at most 4 triangles unless the
//!   SAH prefers up to 16, depth capped at 56 levels so the fixed traversal stack
//!   can never overflow; then collapsed into 8-wide nodes (the largest inner child opened first).
//! - **Layout**: 8-wide nodes of 256 bytes with SoA child bounds; triangles reordered into leaf
//!   order and packed in blocks of four with precomputed data (vertex 0, two edges, unnormalised
//!   normal, SoA), so one block test handles four triangles.
//! - **Traversal**: iterative with a small stack of (child, entry distance); a node's eight child
//!   boxes tested at once, hit children visited nearest first, entries skipped once a closer hit is
//!   known, early exit for any-hit (occlusion) queries.
//! - **Packets** ([`Bvh::closest_packet`]): up to [`PACKET_RAYS`] coherent rays (a camera tile)
//!   traversed together, each with exactly the hit it gets alone.
//! - **Ties**: of two triangles hit at the same distance (coplanar overlapping faces: a curtain
//!   on a wall, a cupboard's back against it) the later one in the mesh wins, since details are
//!   laid over the structure they sit on; whatever the layout and the order of the traversal, so
//!   single rays and packets, and any node width, agree.
//! - **Triangle test**: Möller–Trumbore rearranged around the precomputed normal (one cross product
//!   per lane), with a tolerance of 1e-6 on the barycentric bounds so that rays through a
//!   shared edge never slip between its two triangles.
//! - **Slab test**: node boxes padded by a few ulps, zero direction components replaced by a tiny
//!   value: no NaN, and rays parallel to a face are handled exactly.
//!
//! No `unsafe`: every index comes from the build and is in range by construction.

use crate::math::Vec3;

/// Bins per axis of the binned SAH build.
const BINS: usize = 12;
/// Triangles per leaf below which a node is never split.
const MAX_LEAF: usize = 4;
/// Largest leaf the SAH may choose to keep rather than split.
const MAX_SAH_LEAF: usize = 16;
/// Deepest node level; deeper ranges become (possibly large) leaves.
const MAX_DEPTH: usize = 56;
/// Traversal stack size of the wide hierarchy: at most `ARITY − 1` entries per level, and its
/// depth is at most the binary depth [`MAX_DEPTH`].
const WIDE_STACK_SIZE: usize = (ARITY - 1) * MAX_DEPTH + 8;
/// Stack sizes used when the hierarchy is shallow enough (the small one: up to four levels, a few
/// thousand triangles; the medium one: nine): every ray zeroes its stack, so smaller is faster
/// (32 entries instead of 64 traced random rays 5–15 % faster).
const SMALL_STACK_SIZE: usize = 32;
const MEDIUM_STACK_SIZE: usize = 64;
/// Cost of one node traversal relative to one triangle test (SAH).
const TRAVERSAL_COST: f32 = 1.0;
/// Slab-test widening (Ize 2013: 1 + 2γ₃) so that float error never culls a box the ray touches.
const SLAB_WIDEN: f32 = 1.0 + 2.0 * 3.0 * f32::EPSILON;

/// Which traversal stack size fits a hierarchy.
#[derive(Clone, Copy)]
enum Stack {
    Small,
    Medium,
    Wide,
}

mod build;
mod lanes;
mod packet;

use lanes::{beats, lane_bits, slab, vmax, vmin, Tri4, WideNode, ARITY};

/// Rays per packet of [`Bvh`]'s packet traversal (`packet.rs`; a 4 × 4 tile of pixels). A lane
/// mask is a `u32`, so at most 32.
pub const PACKET_RAYS: usize = 16;

/// A ray's intersection with the hierarchy.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct BvhHit {
    /// Distance along the ray direction in units of `|dir|` (metres for a unit direction).
    pub t: f32,
    /// Index of the triangle in the source mesh.
    pub triangle: u32,
    /// Barycentric weight of vertex 1.
    pub u: f32,
    /// Barycentric weight of vertex 2 (vertex 0 has `1 - u - v`).
    pub v: f32,
    /// Unnormalised geometric normal `(v1 - v0) × (v2 - v0)`.
    pub normal: Vec3,
}

/// Bounding volume hierarchy over a triangle soup.
#[derive(Clone, Debug)]
pub struct Bvh {
    wide_nodes: Vec<WideNode>,
    /// Levels of wide nodes (chooses the traversal stack size).
    wide_depth: usize,
    /// Triangle blocks in leaf order.
    tris: Vec<Tri4>,
    /// Source triangle index of each lane of `tris` (`u32::MAX` for unused lanes).
    ids: Vec<[u32; 4]>,
}

/// Inverse ray direction for the slab test. A zero component would give 0·∞ = NaN on a slab
/// boundary; a huge finite inverse instead makes that axis non-constraining from inside the slab
/// and culling from outside (boxes are padded, see the build).
fn inverse_direction(dir: Vec3) -> [f32; 3] {
    let inv = |d: f32| if d.abs() < 1e-30 { 1e30f32.copysign(d) } else { 1.0 / d };
    [inv(dir.x), inv(dir.y), inv(dir.z)]
}

impl Bvh {
    /// Number of wide nodes (for tests and statistics).
    pub fn num_nodes(&self) -> usize {
        self.wide_nodes.len()
    }

    /// The smallest traversal stack that holds `ARITY − 1` entries per level of this hierarchy.
    fn stack(&self) -> Stack {
        match self.wide_depth * (ARITY - 1) {
            entries if entries < SMALL_STACK_SIZE => Stack::Small,
            entries if entries < MEDIUM_STACK_SIZE => Stack::Medium,
            _ => Stack::Wide,
        }
    }

    /// Nearest hit of `origin + t·dir` with `0 ≤ t < t_max`.
    pub fn closest(&self, origin: Vec3, dir: Vec3, t_max: f32) -> Option<BvhHit> {
        match self.stack() {
            Stack::Small => self.traverse::<false, SMALL_STACK_SIZE>(origin, dir, t_max),
            Stack::Medium => self.traverse::<false, MEDIUM_STACK_SIZE>(origin, dir, t_max),
            Stack::Wide => self.traverse::<false, WIDE_STACK_SIZE>(origin, dir, t_max),
        }
    }

    /// Whether any triangle is hit with `0 ≤ t < t_max` (stops at the first one found).
    pub fn any_hit(&self, origin: Vec3, dir: Vec3, t_max: f32) -> bool {
        let hit = match self.stack() {
            Stack::Small => self.traverse::<true, SMALL_STACK_SIZE>(origin, dir, t_max),
            Stack::Medium => self.traverse::<true, MEDIUM_STACK_SIZE>(origin, dir, t_max),
            Stack::Wide => self.traverse::<true, WIDE_STACK_SIZE>(origin, dir, t_max),
        };
        hit.is_some()
    }

    #[inline(always)]
    /// Traversal with a stack of `STACK` entries, which must exceed `(ARITY − 1) × wide_depth`
    /// (the stack holds at most `ARITY − 1` entries per level of the current path).
    fn traverse<const ANY: bool, const STACK: usize>(&self, origin: Vec3, dir: Vec3, t_max: f32) -> Option<BvhHit> {
        if t_max.is_nan() || t_max <= 0.0 || !origin.is_finite() || !dir.is_finite() || self.tris.is_empty() {
            return None;
        }
        let (o, d) = (origin.to_array(), dir.to_array());
        let inv = inverse_direction(dir);
        // Near/far plane rows of `WideNode::b` per axis, chosen once by the direction's signs.
        let nx = if inv[0] >= 0.0 { 0 } else { 3 };
        let ny = if inv[1] >= 0.0 { 1 } else { 4 };
        let nz = if inv[2] >= 0.0 { 2 } else { 5 };
        let (fx, fy, fz) = (3 - nx, 5 - ny, 7 - nz);
        let mut best_t = t_max;
        let mut best: Option<(usize, usize, f32, f32)> = None;
        // Mesh index of `best`'s triangle, for ties (`u32::MAX` while none: `t_max` is exclusive).
        let mut best_id = u32::MAX;
        // Entries (child, block count, entry distance); at most `ARITY − 1` per level.
        let mut stack = [(0u32, 0u32, 0.0f32); STACK];
        let mut sp = 0usize;
        let (mut child, mut count) = (0u32, 0u32);
        loop {
            if count > 0 {
                let first = child as usize;
                for k in first..first + count as usize {
                    let Some((lane, t, u, v)) = self.tris[k].intersect(o, d, best_t) else { continue };
                    let id = self.ids[k][lane];
                    if beats(t, id, best_t, best_id) {
                        (best_t, best_id) = (t, id);
                        best = Some((k, lane, u, v));
                        if ANY {
                            return self.hit(best_t, best);
                        }
                    }
                }
            } else {
                let node = &self.wide_nodes[child as usize];
                // Slab test of all children at once, written lane-wise on plain arrays so that it
                // compiles to packed SIMD. Unused lanes hold inverted boxes that never pass.
                let x0 = slab(&node.b[nx], o[0], inv[0]);
                let x1 = slab(&node.b[fx], o[0], inv[0]);
                let y0 = slab(&node.b[ny], o[1], inv[1]);
                let y1 = slab(&node.b[fy], o[1], inv[1]);
                let z0 = slab(&node.b[nz], o[2], inv[2]);
                let z1 = slab(&node.b[fz], o[2], inv[2]);
                let t_near = vmax(vmax(x0, y0), vmax(z0, [0.0; ARITY]));
                let t_far = vmin(vmin(vmin(x1, y1), z1), [best_t; ARITY]);
                let t_far: [f32; ARITY] = std::array::from_fn(|i| t_far[i] * SLAB_WIDEN);
                // Hit children sorted by entry distance (insertion sort of at most `ARITY`).
                let mut hits = [(0.0f32, 0u32, 0u32); ARITY];
                let mut n_hits = 0;
                let mut passed = lane_bits::<ARITY>(|i| t_near[i] <= t_far[i]);
                while passed != 0 {
                    let i = passed.trailing_zeros() as usize;
                    passed &= passed - 1;
                    let mut j = n_hits;
                    while j > 0 && hits[j - 1].0 > t_near[i] {
                        hits[j] = hits[j - 1];
                        j -= 1;
                    }
                    hits[j] = (t_near[i], node.child[i], node.count[i]);
                    n_hits += 1;
                }
                if n_hits > 0 {
                    for &(t, c, n) in hits[1..n_hits].iter().rev() {
                        stack[sp] = (c, n, t);
                        sp += 1;
                    }
                    (child, count) = (hits[0].1, hits[0].2);
                    continue;
                }
            }
            // Pop the next entry that can still beat the best hit.
            loop {
                if sp == 0 {
                    return self.hit(best_t, best);
                }
                sp -= 1;
                let (c, n, t_enter) = stack[sp];
                if t_enter <= best_t {
                    (child, count) = (c, n);
                    break;
                }
            }
        }
    }

    fn hit(&self, t: f32, best: Option<(usize, usize, f32, f32)>) -> Option<BvhHit> {
        let (k, lane, u, v) = best?;
        let block = self.tris.get(k)?;
        let normal = Vec3::new(block.n[0][lane], block.n[1][lane], block.n[2][lane]);
        Some(BvhHit { t, triangle: *self.ids.get(k)?.get(lane)?, u, v, normal })
    }
}
