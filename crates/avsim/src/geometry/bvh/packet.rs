//! Packets of coherent rays traversed together: the pixels of a camera tile share an origin and
//! nearly a direction, so they visit nearly the same nodes.
//!
//! One node fetch, one pass over a leaf's triangles and one stack entry serve [`PACKET_RAYS`]
//! rays; the per-ray arithmetic runs over plain `[f32; PACKET_RAYS]` lanes, which compile to
//! packed SIMD. Each ray gets exactly the hit [`Bvh::closest`] gives it: the slab and triangle
//! tests are the single-ray ones, operation for operation, every ray enters only the boxes its
//! own slab test passes (a lane mask per stack entry), and ties between triangles at the same
//! distance go to the later triangle of the mesh in both paths, so the result does not depend on the order
//! in which nodes are visited.

use super::lanes::{beats, fmax, fmin, is_inside, lane_bits, ARITY};
use super::{
    inverse_direction, Bvh, BvhHit, Stack, MEDIUM_STACK_SIZE, PACKET_RAYS, SLAB_WIDEN, SMALL_STACK_SIZE,
    WIDE_STACK_SIZE,
};
use crate::math::Vec3;

/// One value per ray of a packet.
type Lanes = [f32; PACKET_RAYS];

/// The best hit so far of each ray: distance, mesh index of the triangle (for ties), its place
/// (block `slot / 4`, lane `slot % 4`), and barycentrics.
struct Best {
    t: Lanes,
    id: [u32; PACKET_RAYS],
    slot: [u32; PACKET_RAYS],
    u: Lanes,
    v: Lanes,
}

/// Each lane's `best.t` if it is in `mask`, else −∞ (no box or triangle passes below it).
#[inline(always)]
fn limits(best: &Lanes, mask: u32) -> Lanes {
    std::array::from_fn(|r| if (mask >> r) & 1 != 0 { best[r] } else { f32::NEG_INFINITY })
}

/// The smallest of the lanes, by halving (the minimum of a set does not depend on the order).
#[inline(always)]
fn lanes_min(v: &Lanes) -> f32 {
    let mut v = *v;
    let mut width = PACKET_RAYS / 2;
    while width > 0 {
        for r in 0..width {
            v[r] = fmin(v[r], v[r + width]);
        }
        width /= 2;
    }
    v[0]
}

impl Bvh {
    /// Nearest hits of up to [`PACKET_RAYS`] rays `origin + t·dirs[r]`, `0 ≤ t < t_max[r]`,
    /// traversed together; the same hits as [`Bvh::closest`] ray by ray. A lane with a
    /// non-positive or NaN `t_max` or a non-finite direction is inactive and reports `None`.
    pub fn closest_packet(
        &self,
        origin: Vec3,
        dirs: &[Vec3; PACKET_RAYS],
        t_max: &[f32; PACKET_RAYS],
    ) -> [Option<BvhHit>; PACKET_RAYS] {
        match self.stack() {
            Stack::Small => self.traverse_packet::<SMALL_STACK_SIZE>(origin, dirs, t_max),
            Stack::Medium => self.traverse_packet::<MEDIUM_STACK_SIZE>(origin, dirs, t_max),
            Stack::Wide => self.traverse_packet::<WIDE_STACK_SIZE>(origin, dirs, t_max),
        }
    }

    /// Packet traversal with a stack of `STACK` entries (more than `(ARITY − 1) × wide_depth`, as for one ray).
    fn traverse_packet<const STACK: usize>(
        &self,
        origin: Vec3,
        dirs: &[Vec3; PACKET_RAYS],
        t_max: &[f32; PACKET_RAYS],
    ) -> [Option<BvhHit>; PACKET_RAYS] {
        let mut out = [None; PACKET_RAYS];
        if !origin.is_finite() || self.tris.is_empty() {
            return out;
        }
        let o = origin.to_array();
        let mut d = [[0.0f32; PACKET_RAYS]; 3];
        // Inactive lanes keep a zero direction (finite inverse) and a best distance of −∞, so
        // no box and no triangle ever passes for them.
        let mut inv = [[1e30f32; PACKET_RAYS]; 3];
        // Per ray and axis, whether the box's min plane is the near one (as in `Bvh::traverse`).
        let mut min_is_near = [[true; PACKET_RAYS]; 3];
        let mut best = Best {
            t: [f32::NEG_INFINITY; PACKET_RAYS],
            id: [u32::MAX; PACKET_RAYS],
            slot: [0; PACKET_RAYS],
            u: [0.0; PACKET_RAYS],
            v: [0.0; PACKET_RAYS],
        };
        let mut active = 0u32;
        for r in 0..PACKET_RAYS {
            let (dir, t) = (dirs[r], t_max[r]);
            if t.is_nan() || t <= 0.0 || !dir.is_finite() {
                continue;
            }
            let i = inverse_direction(dir);
            for a in 0..3 {
                d[a][r] = dir[a];
                inv[a][r] = i[a];
                min_is_near[a][r] = i[a] >= 0.0;
            }
            best.t[r] = t;
            active |= 1 << r;
        }
        if active == 0 {
            return out;
        }
        // Entries (child, block count, smallest entry distance of its rays, lane mask).
        let mut stack = [(0u32, 0u32, 0.0f32, 0u32); STACK];
        let mut sp = 0usize;
        let (mut child, mut count, mut mask) = (0u32, 0u32, active);
        loop {
            if count > 0 {
                self.leaf_packet(child as usize, count as usize, o, &d, mask, &mut best);
            } else {
                let node = &self.wide_nodes[child as usize];
                let limit = limits(&best.t, mask);
                let mut hits = [(0.0f32, 0u32, 0u32, 0u32); ARITY];
                let mut n_hits = 0;
                for c in 0..ARITY {
                    if !node.is_used(c) {
                        break;
                    }
                    let lo = [node.b[0][c] - o[0], node.b[1][c] - o[1], node.b[2][c] - o[2]];
                    let hi = [node.b[3][c] - o[0], node.b[4][c] - o[1], node.b[5][c] - o[2]];
                    // The single-ray slab test of `Bvh::traverse`, lane by lane; the entry
                    // distance of each ray that passes, +∞ for the others.
                    let mut entry = [f32::INFINITY; PACKET_RAYS];
                    for r in 0..PACKET_RAYS {
                        let plane = |a: usize, near: bool| {
                            let b = if min_is_near[a][r] == near { lo[a] } else { hi[a] };
                            b * inv[a][r]
                        };
                        let t_near = fmax(fmax(plane(0, true), plane(1, true)), fmax(plane(2, true), 0.0));
                        let t_far =
                            fmin(fmin(fmin(plane(0, false), plane(1, false)), plane(2, false)), limit[r]) * SLAB_WIDEN;
                        entry[r] = if t_near <= t_far { t_near } else { f32::INFINITY };
                    }
                    let passed = lane_bits::<PACKET_RAYS>(|r| entry[r] < f32::INFINITY);
                    let t_enter = lanes_min(&entry);
                    if passed != 0 {
                        let mut j = n_hits;
                        while j > 0 && hits[j - 1].0 > t_enter {
                            hits[j] = hits[j - 1];
                            j -= 1;
                        }
                        hits[j] = (t_enter, node.child[c], node.count[c], passed);
                        n_hits += 1;
                    }
                }
                if n_hits > 0 {
                    for &(t, c, n, m) in hits[1..n_hits].iter().rev() {
                        stack[sp] = (c, n, t, m);
                        sp += 1;
                    }
                    (child, count, mask) = (hits[0].1, hits[0].2, hits[0].3);
                    continue;
                }
            }
            // Pop the next entry with a ray whose best hit it can still beat.
            loop {
                if sp == 0 {
                    // A first hit is strictly below `t_max` (ties replace only an earlier hit).
                    let found = active & lane_bits::<PACKET_RAYS>(|r| best.t[r] < t_max[r]);
                    for (r, slot) in out.iter_mut().enumerate() {
                        if (found >> r) & 1 != 0 {
                            let (k, lane) = ((best.slot[r] / 4) as usize, (best.slot[r] % 4) as usize);
                            *slot = self.hit(best.t[r], Some((k, lane, best.u[r], best.v[r])));
                        }
                    }
                    return out;
                }
                sp -= 1;
                let (c, n, t_enter, m) = stack[sp];
                let live = lane_bits::<PACKET_RAYS>(|r| t_enter <= best.t[r]);
                if m & live != 0 {
                    (child, count, mask) = (c, n, m & live);
                    break;
                }
            }
        }
    }

    /// The rays of `mask` against the `count` triangle blocks from `first`: the single-ray
    /// test of `Tri4::intersect`, lane by lane, keeping each ray's nearest (the later triangle of
    /// the mesh on ties).
    #[inline(always)]
    fn leaf_packet(&self, first: usize, count: usize, o: [f32; 3], d: &[Lanes; 3], mask: u32, best: &mut Best) {
        let mut limit = limits(&best.t, mask);
        for k in first..first + count {
            let block = &self.tris[k];
            for (i, &id) in self.ids[k].iter().enumerate() {
                let offset = block.offset(i, o);
                let slot = (4 * k + i) as u32;
                for r in 0..PACKET_RAYS {
                    let (t, u, v) = block.solve(i, offset, [d[0][r], d[1][r], d[2][r]]);
                    let ok = beats(t, id, limit[r], best.id[r]) && is_inside(t, u, v);
                    limit[r] = if ok { t } else { limit[r] };
                    best.id[r] = if ok { id } else { best.id[r] };
                    best.slot[r] = if ok { slot } else { best.slot[r] };
                    best.u[r] = if ok { u } else { best.u[r] };
                    best.v[r] = if ok { v } else { best.v[r] };
                }
            }
        }
        for (r, (t, limit)) in best.t.iter_mut().zip(limit).enumerate() {
            if (mask >> r) & 1 != 0 {
                *t = limit;
            }
        }
    }
}
