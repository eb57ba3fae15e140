//! A bounding volume hierarchy over triangles, built for ray queries.
//!
//! - **Build**: binned surface-area heuristic (12 bins per axis), iterative (no recursion), leaves of
//!   at most [`MAX_LEAF`] triangles unless the SAH prefers fewer, depth capped at [`MAX_DEPTH`] so the
//!   fixed traversal stack can never overflow.
//! - **Layout**: flattened 32-byte nodes, the two children of an inner node stored side by side;
//!   triangles reordered into leaf order with their data precomputed (vertex 0, two edges and the
//!   unnormalised normal: 48 bytes each).
//! - **Traversal**: iterative with a small stack of (node, entry distance), near child first,
//!   far entries skipped once a closer hit is known, early exit for any-hit (occlusion) queries.
//! - **Triangle test**: Möller–Trumbore rearranged around the precomputed normal (one cross product
//!   per candidate), with a relative tolerance of [`BARY_EPS`] on the barycentric bounds so that rays
//!   through a shared edge never slip between its two triangles.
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
/// Traversal stack size; must exceed [`MAX_DEPTH`].
const STACK_SIZE: usize = 64;
/// Cost of one node traversal relative to one triangle test (SAH).
const TRAVERSAL_COST: f32 = 1.0;
/// Tolerance on barycentric coordinates (watertight enough for shared edges).
const BARY_EPS: f32 = 1e-6;
/// Slab-test widening (Ize 2013: 1 + 2γ₃) so that float error never culls a box the ray touches.
const SLAB_WIDEN: f32 = 1.0 + 2.0 * 3.0 * f32::EPSILON;

/// One flattened node: bounds, and either the first child (inner, `count == 0`) or the first
/// triangle of a leaf (`count > 0`).
#[derive(Clone, Copy, Debug)]
#[repr(C)]
struct Node {
    min: [f32; 3],
    first: u32,
    max: [f32; 3],
    count: u32,
}

/// Precomputed triangle: `v0`, `e1 = v1 - v0`, `e2 = v2 - v0`, `n = e1 × e2`.
#[derive(Clone, Copy, Debug)]
#[repr(C)]
struct Tri {
    v0: [f32; 3],
    e1: [f32; 3],
    e2: [f32; 3],
    n: [f32; 3],
}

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
    nodes: Vec<Node>,
    tris: Vec<Tri>,
    /// Source triangle index of each entry of `tris`.
    ids: Vec<u32>,
}

#[derive(Clone, Copy)]
struct Bounds {
    min: Vec3,
    max: Vec3,
}

impl Bounds {
    const EMPTY: Bounds = Bounds { min: Vec3::splat(f32::INFINITY), max: Vec3::splat(f32::NEG_INFINITY) };

    fn grow(&mut self, p: Vec3) {
        self.min = self.min.min(p);
        self.max = self.max.max(p);
    }

    fn join(&mut self, b: &Bounds) {
        self.min = self.min.min(b.min);
        self.max = self.max.max(b.max);
    }

    /// Half the surface area (the constant factor does not matter for the SAH).
    fn half_area(&self) -> f32 {
        let e = (self.max - self.min).max(Vec3::ZERO);
        e.x * e.y + e.y * e.z + e.z * e.x
    }
}

/// Precomputed per-ray values of the slab test.
struct RayData {
    origin: [f32; 3],
    inv_dir: [f32; 3],
}

impl RayData {
    fn new(origin: Vec3, dir: Vec3) -> Self {
        // A zero component would give 0·∞ = NaN on a slab boundary; a huge finite inverse instead
        // makes that axis non-constraining from inside the slab and culling from outside.
        let inv = |d: f32| if d.abs() < 1e-30 { 1e30f32.copysign(d) } else { 1.0 / d };
        RayData { origin: origin.to_array(), inv_dir: [inv(dir.x), inv(dir.y), inv(dir.z)] }
    }

    /// Entry distance of the ray into the node's box within `[0, t_max]`, if it enters.
    #[inline(always)]
    fn enter(&self, n: &Node, t_max: f32) -> Option<f32> {
        let mut t0 = 0.0f32;
        let mut t1 = t_max;
        for a in 0..3 {
            let ta = (n.min[a] - self.origin[a]) * self.inv_dir[a];
            let tb = (n.max[a] - self.origin[a]) * self.inv_dir[a];
            t0 = t0.max(ta.min(tb));
            t1 = t1.min(ta.max(tb) * SLAB_WIDEN);
        }
        (t0 <= t1).then_some(t0)
    }
}

#[inline(always)]
fn dot(a: [f32; 3], b: [f32; 3]) -> f32 {
    a[0] * b[0] + a[1] * b[1] + a[2] * b[2]
}

#[inline(always)]
fn cross(a: [f32; 3], b: [f32; 3]) -> [f32; 3] {
    [a[1] * b[2] - a[2] * b[1], a[2] * b[0] - a[0] * b[2], a[0] * b[1] - a[1] * b[0]]
}

impl Tri {
    /// Ray–triangle test: `(t, u, v)` when the ray hits within `[0, t_max)`.
    ///
    /// Solves `o + t·d = v0 + u·e1 + v·e2` by Cramer's rule with `den = d·n`, `s = o - v0`,
    /// `q = d × s`: `t = -(s·n)/den`, `u = (e2·q)/den`, `v = -(e1·q)/den`.
    #[inline(always)]
    fn intersect(&self, o: [f32; 3], d: [f32; 3], t_max: f32) -> Option<(f32, f32, f32)> {
        let den = dot(d, self.n);
        if den == 0.0 || !den.is_finite() {
            return None; // parallel to the plane, or degenerate
        }
        let inv = 1.0 / den;
        let s = [o[0] - self.v0[0], o[1] - self.v0[1], o[2] - self.v0[2]];
        let t = -dot(s, self.n) * inv;
        if !(t >= 0.0 && t < t_max) {
            return None;
        }
        let q = cross(d, s);
        let u = dot(self.e2, q) * inv;
        let v = -dot(self.e1, q) * inv;
        if u >= -BARY_EPS && v >= -BARY_EPS && u + v <= 1.0 + BARY_EPS {
            Some((t, u, v))
        } else {
            None
        }
    }
}

/// A range of triangle references awaiting a decision (split or leaf).
struct Task {
    node: usize,
    start: usize,
    end: usize,
    depth: usize,
}

impl Bvh {
    /// Builds the hierarchy over `triangles` (indices into `positions`, all in range).
    ///
    /// Degenerate triangles are kept (they never report a hit). Cost: O(n log n), a few ms for
    /// 10k triangles on one core.
    pub fn build(positions: &[Vec3], triangles: &[[u32; 3]]) -> Bvh {
        let vertex = |i: u32| positions.get(i as usize).copied().unwrap_or(Vec3::ZERO);
        let n = triangles.len();
        let mut boxes = Vec::with_capacity(n);
        let mut centroids = Vec::with_capacity(n);
        for t in triangles {
            let (a, b, c) = (vertex(t[0]), vertex(t[1]), vertex(t[2]));
            let mut bb = Bounds::EMPTY;
            bb.grow(a);
            bb.grow(b);
            bb.grow(c);
            centroids.push((bb.min + bb.max) * 0.5);
            boxes.push(bb);
        }
        let mut refs: Vec<u32> = (0..n as u32).collect();
        let mut nodes = Vec::with_capacity(2 * n.max(1));
        nodes.push(Node { min: [0.0; 3], first: 0, max: [0.0; 3], count: 0 });
        let mut tasks = vec![Task { node: 0, start: 0, end: n, depth: 0 }];
        while let Some(task) = tasks.pop() {
            let range = &mut refs[task.start..task.end];
            let mut bounds = Bounds::EMPTY;
            let mut cbounds = Bounds::EMPTY;
            for &r in range.iter() {
                bounds.join(&boxes[r as usize]);
                cbounds.grow(centroids[r as usize]);
            }
            let count = range.len();
            let split = if count <= MAX_LEAF || task.depth >= MAX_DEPTH {
                None
            } else {
                Self::choose_split(range, &boxes, &centroids, &bounds, &cbounds)
            };
            let left = nodes.len();
            let node = &mut nodes[task.node];
            // Padding by a few ulps makes the slab test exact for rays parallel to a face: an origin
            // on the geometry's bounding plane is strictly inside, one on the padded plane sees no
            // geometry along that axis anyway.
            let pad = |c: Vec3| c.abs() * (8.0 * f32::EPSILON) + Vec3::splat(1e-6);
            node.min = (bounds.min - pad(bounds.min)).to_array();
            node.max = (bounds.max + pad(bounds.max)).to_array();
            let Some(mid) = split else {
                node.first = task.start as u32;
                node.count = count.max(1) as u32;
                if count == 0 {
                    // Only for an empty mesh: an empty box that no ray enters.
                    node.min = [f32::INFINITY; 3];
                    node.max = [f32::NEG_INFINITY; 3];
                    node.count = 0;
                    node.first = u32::MAX;
                }
                continue;
            };
            node.first = left as u32;
            node.count = 0;
            nodes.push(Node { min: [0.0; 3], first: 0, max: [0.0; 3], count: 0 });
            nodes.push(Node { min: [0.0; 3], first: 0, max: [0.0; 3], count: 0 });
            let mid = task.start + mid;
            tasks.push(Task { node: left, start: task.start, end: mid, depth: task.depth + 1 });
            tasks.push(Task { node: left + 1, start: mid, end: task.end, depth: task.depth + 1 });
        }
        let mut tris = Vec::with_capacity(n);
        for &r in &refs {
            let t = triangles[r as usize];
            let (a, b, c) = (vertex(t[0]), vertex(t[1]), vertex(t[2]));
            let (e1, e2) = (b - a, c - a);
            tris.push(Tri { v0: a.to_array(), e1: e1.to_array(), e2: e2.to_array(), n: e1.cross(e2).to_array() });
        }
        Bvh { nodes, tris, ids: refs }
    }

    /// Picks a split of `range` by binned SAH and partitions it in place; returns the size of
    /// the left part, or `None` when a leaf is cheaper.
    fn choose_split(
        range: &mut [u32],
        boxes: &[Bounds],
        centroids: &[Vec3],
        bounds: &Bounds,
        cbounds: &Bounds,
    ) -> Option<usize> {
        let count = range.len();
        let extent = cbounds.max - cbounds.min;
        let mut best: Option<(f32, usize, usize)> = None; // (cost, axis, bin boundary)
        for axis in 0..3 {
            if !(extent[axis] > 0.0) {
                continue;
            }
            let scale = BINS as f32 / extent[axis];
            let bin_of = |c: Vec3| (((c[axis] - cbounds.min[axis]) * scale) as usize).min(BINS - 1);
            let mut bin_bounds = [Bounds::EMPTY; BINS];
            let mut bin_count = [0usize; BINS];
            for &r in range.iter() {
                let b = bin_of(centroids[r as usize]);
                bin_count[b] += 1;
                bin_bounds[b].join(&boxes[r as usize]);
            }
            // Sweep from the right to get the right-side areas, then from the left.
            let mut right_area = [0.0f32; BINS];
            let mut acc = Bounds::EMPTY;
            let mut acc_n = 0;
            let mut right_n = [0usize; BINS];
            for i in (1..BINS).rev() {
                acc.join(&bin_bounds[i]);
                acc_n += bin_count[i];
                right_area[i] = acc.half_area();
                right_n[i] = acc_n;
            }
            let mut acc = Bounds::EMPTY;
            let mut acc_n = 0;
            for i in 1..BINS {
                acc.join(&bin_bounds[i - 1]);
                acc_n += bin_count[i - 1];
                if acc_n == 0 || right_n[i] == 0 {
                    continue;
                }
                let cost = acc.half_area() * acc_n as f32 + right_area[i] * right_n[i] as f32;
                if best.is_none_or(|(c, _, _)| cost < c) {
                    best = Some((cost, axis, i));
                }
            }
        }
        let area = bounds.half_area();
        let Some((cost, axis, boundary)) = best else {
            // All centroids coincide: split by object count so the build always progresses.
            return (count > MAX_SAH_LEAF).then_some(count / 2);
        };
        let split_cost = TRAVERSAL_COST * area + cost;
        let leaf_cost = area * count as f32;
        if split_cost >= leaf_cost && count <= MAX_SAH_LEAF {
            return None;
        }
        let scale = BINS as f32 / extent[axis];
        let min = cbounds.min[axis];
        let goes_left = |r: u32| {
            let c = centroids[r as usize][axis];
            ((((c - min) * scale) as usize).min(BINS - 1)) < boundary
        };
        // In-place partition.
        let mut i = 0;
        let mut j = count;
        while i < j {
            if goes_left(range[i]) {
                i += 1;
            } else {
                j -= 1;
                range.swap(i, j);
            }
        }
        (i > 0 && i < count).then_some(i).or(Some(count / 2))
    }

    /// Number of nodes (for tests and statistics).
    pub fn num_nodes(&self) -> usize {
        self.nodes.len()
    }

    /// Nearest hit of `origin + t·dir` with `0 ≤ t < t_max`.
    pub fn closest(&self, origin: Vec3, dir: Vec3, t_max: f32) -> Option<BvhHit> {
        self.traverse::<false>(origin, dir, t_max)
    }

    /// Whether any triangle is hit with `0 ≤ t < t_max` (stops at the first one found).
    pub fn any_hit(&self, origin: Vec3, dir: Vec3, t_max: f32) -> bool {
        self.traverse::<true>(origin, dir, t_max).is_some()
    }

    #[inline(always)]
    fn traverse<const ANY: bool>(&self, origin: Vec3, dir: Vec3, t_max: f32) -> Option<BvhHit> {
        if !(t_max > 0.0) || !origin.is_finite() || !dir.is_finite() || self.tris.is_empty() {
            return None;
        }
        let ray = RayData::new(origin, dir);
        let (o, d) = (origin.to_array(), dir.to_array());
        let mut best_t = t_max;
        let mut best: Option<(usize, f32, f32)> = None;
        let mut stack = [(0u32, 0.0f32); STACK_SIZE];
        let mut sp = 0usize;
        let Some(root) = self.nodes.first() else { return None };
        if ray.enter(root, best_t).is_none() {
            return None;
        }
        let mut idx = 0usize;
        loop {
            let node = &self.nodes[idx];
            if node.count > 0 {
                let first = node.first as usize;
                for k in first..first + node.count as usize {
                    if let Some((t, u, v)) = self.tris[k].intersect(o, d, best_t) {
                        best_t = t;
                        best = Some((k, u, v));
                        if ANY {
                            return self.hit(best_t, best);
                        }
                    }
                }
            } else {
                let left = node.first as usize;
                let tl = ray.enter(&self.nodes[left], best_t);
                let tr = ray.enter(&self.nodes[left + 1], best_t);
                match (tl, tr) {
                    (Some(a), Some(b)) => {
                        let (near, far, t_far) = if a <= b { (left, left + 1, b) } else { (left + 1, left, a) };
                        // The stack holds at most one entry per level (depth ≤ MAX_DEPTH < STACK_SIZE).
                        stack[sp] = (far as u32, t_far);
                        sp += 1;
                        idx = near;
                        continue;
                    }
                    (Some(_), None) => {
                        idx = left;
                        continue;
                    }
                    (None, Some(_)) => {
                        idx = left + 1;
                        continue;
                    }
                    (None, None) => {}
                }
            }
            // Pop the next entry that can still beat the best hit.
            loop {
                if sp == 0 {
                    return self.hit(best_t, best);
                }
                sp -= 1;
                let (next, t_enter) = stack[sp];
                if t_enter <= best_t {
                    idx = next as usize;
                    break;
                }
            }
        }
    }

    #[cfg(test)]
    fn count(&self, origin: Vec3, dir: Vec3, t_max: f32) -> (usize, usize) {
        let ray = RayData::new(origin, dir);
        let (o, d) = (origin.to_array(), dir.to_array());
        let mut best_t = t_max;
        let mut stack = vec![(0usize, 0.0f32)];
        let (mut nv, mut tv) = (0, 0);
        while let Some((idx, te)) = stack.pop() {
            if te > best_t {
                continue;
            }
            let node = &self.nodes[idx];
            nv += 1;
            if node.count > 0 {
                for k in node.first as usize..(node.first + node.count) as usize {
                    tv += 1;
                    if let Some((t, _, _)) = self.tris[k].intersect(o, d, best_t) {
                        best_t = t;
                    }
                }
            } else {
                let l = node.first as usize;
                let a = ray.enter(&self.nodes[l], best_t);
                let b = ray.enter(&self.nodes[l + 1], best_t);
                let mut v = vec![];
                if let Some(a) = a {
                    v.push((l, a));
                }
                if let Some(b) = b {
                    v.push((l + 1, b));
                }
                v.sort_by(|x, y| y.1.total_cmp(&x.1));
                stack.extend(v);
            }
        }
        (nv, tv)
    }

    fn hit(&self, t: f32, best: Option<(usize, f32, f32)>) -> Option<BvhHit> {
        let (k, u, v) = best?;
        let tri = self.tris.get(k)?;
        Some(BvhHit { t, triangle: *self.ids.get(k)?, u, v, normal: Vec3::from_array(tri.n) })
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn print_stats() {
        let mesh = crate::render::fixture::box_apartment(0, 7);
        let t0 = std::time::Instant::now();
        let bvh = Bvh::build(&mesh.positions, &mesh.triangles);
        let dt = t0.elapsed();
        let leaves: Vec<&Node> = bvh.nodes.iter().filter(|n| n.count > 0).collect();
        let max_leaf = leaves.iter().map(|n| n.count).max().unwrap();
        let mean_leaf = leaves.iter().map(|n| n.count).sum::<u32>() as f32 / leaves.len() as f32;
        // depth
        let mut depth = vec![0usize; bvh.nodes.len()];
        let mut maxd = 0;
        for i in 0..bvh.nodes.len() {
            let n = bvh.nodes[i];
            if n.count == 0 {
                depth[n.first as usize] = depth[i] + 1;
                depth[n.first as usize + 1] = depth[i] + 1;
                maxd = maxd.max(depth[i] + 1);
            }
        }
        // Count work per random ray.
        use rand::{RngExt, SeedableRng};
        let mut rng = rand_chacha::ChaCha8Rng::seed_from_u64(1);
        let b = mesh.bounds();
        let (mut nodes_v, mut tris_v) = (0usize, 0usize);
        let n = 20000;
        let t0 = std::time::Instant::now();
        for _ in 0..n {
            let o = Vec3::new(
                rng.random_range(b.min.x..b.max.x),
                rng.random_range(b.min.y..b.max.y),
                rng.random_range(b.min.z..b.max.z),
            );
            let d = Vec3::new(
                rng.random_range(-1.0..1.0f32),
                rng.random_range(-1.0..1.0f32),
                rng.random_range(-1.0..1.0f32),
            )
            .normalize();
            let (nv, tv) = bvh.count(o, d, f32::INFINITY);
            nodes_v += nv;
            tris_v += tv;
        }
        eprintln!(
            "per ray: nodes {} tris {} time {:?}",
            nodes_v as f32 / n as f32,
            tris_v as f32 / n as f32,
            t0.elapsed() / n
        );
        let mut rng = rand_chacha::ChaCha8Rng::seed_from_u64(1);
        let rays: Vec<(Vec3, Vec3)> = (0..n)
            .map(|_| {
                let o = Vec3::new(
                    rng.random_range(b.min.x..b.max.x),
                    rng.random_range(b.min.y..b.max.y),
                    rng.random_range(b.min.z..b.max.z),
                );
                let d = Vec3::new(
                    rng.random_range(-1.0..1.0f32),
                    rng.random_range(-1.0..1.0f32),
                    rng.random_range(-1.0..1.0f32),
                )
                .normalize();
                (o, d)
            })
            .collect();
        let t0 = std::time::Instant::now();
        let mut hits = 0;
        for _ in 0..10 {
            for &(o, d) in &rays {
                hits += bvh.closest(o, d, f32::INFINITY).is_some() as usize;
            }
        }
        eprintln!("closest: {:?} per ray, hits {hits}", t0.elapsed() / (10 * n));
        eprintln!(
            "build {dt:?} nodes {} leaves {} max_leaf {max_leaf} mean_leaf {mean_leaf} depth {maxd}",
            bvh.nodes.len(),
            leaves.len()
        );
    }
}
