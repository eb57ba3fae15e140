//! A bounding volume hierarchy over triangles, built for ray queries.
//!
//! - **Build**: binned surface-area heuristic (12 bins on each axis) into a binary tree of
//!   32-byte nodes, iterative (no recursion), leaves of at most 4 triangles unless the
//!   SAH prefers up to 16, depth capped at 56 levels so the fixed traversal stack
//!   can never overflow; then collapsed into 4-wide nodes (the largest inner child opened first).
//! - **Layout**: 4-wide nodes of 128 bytes with SoA child bounds; triangles reordered into leaf
//!   order and packed in blocks of four with precomputed data (vertex 0, two edges, unnormalised
//!   normal, SoA), so one block test handles four triangles.
//! - **Traversal**: iterative with a small stack of (child, entry distance); the four child boxes
//!   tested at once, hit children visited nearest first, entries skipped once a closer hit is
//!   known, early exit for any-hit (occlusion) queries.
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
/// Traversal stack size of the 4-wide hierarchy: at most three entries per level, and its depth
/// is at most the binary depth [`MAX_DEPTH`].
const STACK4_SIZE: usize = 3 * MAX_DEPTH + 8;
/// Stack size used when the hierarchy is shallow enough (most scenes): less to initialise per ray.
const SMALL_STACK_SIZE: usize = 48;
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

/// A 4-wide node: bounds of up to four children in SoA rows `[min x, min y, min z, max x, max y,
/// max z]`, and per child either an inner node index (`count == 0`) or a leaf's first block and
/// number of 4-triangle blocks. Unused lanes hold inverted boxes. 128 bytes, cache-line aligned.
#[derive(Clone, Copy, Debug)]
#[repr(C, align(64))]
struct Node4 {
    b: [[f32; 4]; 6],
    child: [u32; 4],
    count: [u32; 4],
}

impl Node4 {
    fn set(&mut self, lane: usize, n: &Node) {
        for a in 0..3 {
            self.b[a][lane] = n.min[a];
            self.b[a + 3][lane] = n.max[a];
        }
        self.child[lane] = n.first;
        self.count[lane] = n.count;
    }
}

/// `(b - o) · inv` per lane: slab plane distances along the ray.
#[inline(always)]
fn slab(b: &[f32; 4], o: f32, inv: f32) -> [f32; 4] {
    [(b[0] - o) * inv, (b[1] - o) * inv, (b[2] - o) * inv, (b[3] - o) * inv]
}

#[inline(always)]
fn vmax(a: [f32; 4], b: [f32; 4]) -> [f32; 4] {
    [fmax(a[0], b[0]), fmax(a[1], b[1]), fmax(a[2], b[2]), fmax(a[3], b[3])]
}

#[inline(always)]
fn vmin(a: [f32; 4], b: [f32; 4]) -> [f32; 4] {
    [fmin(a[0], b[0]), fmin(a[1], b[1]), fmin(a[2], b[2]), fmin(a[3], b[3])]
}

/// Max/min by comparison: one instruction each (`f32::max` also orders NaN, which costs more);
/// the slab test produces no NaN because inverse directions are finite.
#[inline(always)]
fn fmax(a: f32, b: f32) -> f32 {
    if a > b {
        a
    } else {
        b
    }
}

#[inline(always)]
fn fmin(a: f32, b: f32) -> f32 {
    if a < b {
        a
    } else {
        b
    }
}

/// Four precomputed triangles in SoA rows: `v0` (x, y, z), `e1 = v1 - v0`, `e2 = v2 - v0`,
/// `n = e1 × e2`. Unused lanes have `n = 0` and never hit.
#[derive(Clone, Copy, Debug, Default)]
struct Tri4 {
    v0: [[f32; 4]; 3],
    e1: [[f32; 4]; 3],
    e2: [[f32; 4]; 3],
    n: [[f32; 4]; 3],
}

impl Tri4 {
    fn set(&mut self, lane: usize, a: Vec3, b: Vec3, c: Vec3) {
        let (e1, e2) = (b - a, c - a);
        let n = e1.cross(e2);
        for k in 0..3 {
            self.v0[k][lane] = a[k];
            self.e1[k][lane] = e1[k];
            self.e2[k][lane] = e2[k];
            self.n[k][lane] = n[k];
        }
    }

    /// Ray against the four triangles at once: the nearest `(lane, t, u, v)` with `0 ≤ t < t_max`.
    ///
    /// Solves `o + t·d = v0 + u·e1 + v·e2` by Cramer's rule with `den = d·n`, `s = o - v0`,
    /// `q = d × s`: `t = -(s·n)/den`, `u = (e2·q)/den`, `v = -(e1·q)/den`. Branch-free over
    /// plain arrays so the lanes auto-vectorise.
    #[inline(always)]
    fn intersect(&self, o: [f32; 3], d: [f32; 3], t_max: f32) -> Option<(usize, f32, f32, f32)> {
        let mut t = [f32::INFINITY; 4];
        let mut u = [0.0f32; 4];
        let mut v = [0.0f32; 4];
        for i in 0..4 {
            let (nx, ny, nz) = (self.n[0][i], self.n[1][i], self.n[2][i]);
            let den = d[0] * nx + d[1] * ny + d[2] * nz;
            let (sx, sy, sz) = (o[0] - self.v0[0][i], o[1] - self.v0[1][i], o[2] - self.v0[2][i]);
            let (qx, qy, qz) = (d[1] * sz - d[2] * sy, d[2] * sx - d[0] * sz, d[0] * sy - d[1] * sx);
            let inv = 1.0 / den;
            let ti = -(sx * nx + sy * ny + sz * nz) * inv;
            let ui = (self.e2[0][i] * qx + self.e2[1][i] * qy + self.e2[2][i] * qz) * inv;
            let vi = -(self.e1[0][i] * qx + self.e1[1][i] * qy + self.e1[2][i] * qz) * inv;
            // Comparisons are false for NaN (den = 0: parallel or degenerate), so those miss.
            let ok = ti >= 0.0 && ti < t_max && ui >= -BARY_EPS && vi >= -BARY_EPS && ui + vi <= 1.0 + BARY_EPS;
            t[i] = if ok { ti } else { f32::INFINITY };
            u[i] = ui;
            v[i] = vi;
        }
        let mut best = 0;
        for i in 1..4 {
            if t[i] < t[best] {
                best = i;
            }
        }
        (t[best] < t_max).then(|| (best, t[best], u[best], v[best]))
    }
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
    nodes4: Vec<Node4>,
    /// Levels of 4-wide nodes (chooses the traversal stack size).
    depth4: usize,
    /// Triangle blocks in leaf order.
    tris: Vec<Tri4>,
    /// Source triangle index of each lane of `tris` (`u32::MAX` for unused lanes).
    ids: Vec<[u32; 4]>,
}

#[derive(Clone, Copy)]
struct Bounds {
    min: Vec3,
    max: Vec3,
}

impl Bounds {
    const EMPTY: Bounds = Bounds { min: Vec3::splat(f32::INFINITY), max: Vec3::splat(f32::NEG_INFINITY) };

    fn grow(&mut self, p: Vec3) {
        self.join(&Bounds { min: p, max: p });
    }

    /// Comparison-based min/max (vertices are finite: no NaN to order).
    #[inline(always)]
    fn join(&mut self, b: &Bounds) {
        self.min = Vec3::new(fmin(self.min.x, b.min.x), fmin(self.min.y, b.min.y), fmin(self.min.z, b.min.z));
        self.max = Vec3::new(fmax(self.max.x, b.max.x), fmax(self.max.y, b.max.y), fmax(self.max.z, b.max.z));
    }

    /// Half the surface area (the constant factor does not matter for the SAH).
    fn half_area(&self) -> f32 {
        let e = (self.max - self.min).max(Vec3::ZERO);
        e.x * e.y + e.y * e.z + e.z * e.x
    }
}

/// Inverse ray direction for the slab test. A zero component would give 0·∞ = NaN on a slab
/// boundary; a huge finite inverse instead makes that axis non-constraining from inside the slab
/// and culling from outside (boxes are padded, see the build).
fn inverse_direction(dir: Vec3) -> [f32; 3] {
    let inv = |d: f32| if d.abs() < 1e-30 { 1e30f32.copysign(d) } else { 1.0 / d };
    [inv(dir.x), inv(dir.y), inv(dir.z)]
}

/// A triangle reference during the build.
#[derive(Clone, Copy)]
struct Item {
    bounds: Bounds,
    centroid: Vec3,
    id: u32,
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
        if n == 0 {
            return Bvh { nodes4: Vec::new(), depth4: 0, tris: Vec::new(), ids: Vec::new() };
        }
        // Build items hold their bounds inline (sequential access while binning and partitioning).
        let mut refs: Vec<Item> = Vec::with_capacity(n);
        for t in triangles {
            let (a, b, c) = (vertex(t[0]), vertex(t[1]), vertex(t[2]));
            let mut bb = Bounds::EMPTY;
            bb.grow(a);
            bb.grow(b);
            bb.grow(c);
            refs.push(Item { bounds: bb, centroid: (bb.min + bb.max) * 0.5, id: refs.len() as u32 });
        }
        let mut nodes = Vec::with_capacity(2 * n.max(1));
        nodes.push(Node { min: [0.0; 3], first: 0, max: [0.0; 3], count: 0 });
        let mut tasks = vec![Task { node: 0, start: 0, end: n, depth: 0 }];
        while let Some(task) = tasks.pop() {
            let range = &mut refs[task.start..task.end];
            let mut bounds = Bounds::EMPTY;
            let mut cbounds = Bounds::EMPTY;
            for item in range.iter() {
                bounds.join(&item.bounds);
                cbounds.grow(item.centroid);
            }
            let count = range.len();
            let split = if count <= MAX_LEAF || task.depth >= MAX_DEPTH {
                None
            } else {
                Self::choose_split(range, &bounds, &cbounds)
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
        let mut bvh = Bvh {
            nodes4: Vec::new(),
            depth4: 0,
            tris: Vec::with_capacity(n / 2 + 1),
            ids: Vec::with_capacity(n / 2 + 1),
        };
        // Leaf ranges of `refs` become runs of 4-triangle blocks.
        let mut leaf = |first: u32, count: u32| -> (u32, u32) {
            let start = bvh.tris.len() as u32;
            let range = refs.get(first as usize..(first + count) as usize).unwrap_or(&[]);
            for chunk in range.chunks(4) {
                let mut block = Tri4::default();
                let mut ids = [u32::MAX; 4];
                for (lane, item) in chunk.iter().enumerate() {
                    let r = item.id;
                    let t = triangles[r as usize];
                    block.set(lane, vertex(t[0]), vertex(t[1]), vertex(t[2]));
                    ids[lane] = r;
                }
                bvh.tris.push(block);
                bvh.ids.push(ids);
            }
            (start, bvh.tris.len() as u32 - start)
        };
        (bvh.nodes4, bvh.depth4) = Self::collapse(&nodes, &mut leaf);
        bvh
    }

    /// Picks a split of `range` by binned SAH and partitions it in place; returns the size of
    /// the left part, or `None` when a leaf is cheaper.
    fn choose_split(range: &mut [Item], bounds: &Bounds, cbounds: &Bounds) -> Option<usize> {
        let count = range.len();
        let extent = cbounds.max - cbounds.min;
        let mut best: Option<(f32, usize, usize)> = None; // (cost, axis, bin boundary)
        for axis in 0..3 {
            if extent[axis].partial_cmp(&0.0) != Some(std::cmp::Ordering::Greater) {
                continue;
            }
            let scale = BINS as f32 / extent[axis];
            let bin_of = |c: Vec3| (((c[axis] - cbounds.min[axis]) * scale) as usize).min(BINS - 1);
            let mut bin_bounds = [Bounds::EMPTY; BINS];
            let mut bin_count = [0usize; BINS];
            for item in range.iter() {
                let b = bin_of(item.centroid);
                bin_count[b] += 1;
                bin_bounds[b].join(&item.bounds);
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
        let goes_left = |item: &Item| {
            let c = item.centroid[axis];
            ((((c - min) * scale) as usize).min(BINS - 1)) < boundary
        };
        // In-place partition.
        let mut i = 0;
        let mut j = count;
        while i < j {
            if goes_left(&range[i]) {
                i += 1;
            } else {
                j -= 1;
                range.swap(i, j);
            }
        }
        (i > 0 && i < count).then_some(i).or(Some(count / 2))
    }

    /// Number of 4-wide nodes (for tests and statistics).
    pub fn num_nodes(&self) -> usize {
        self.nodes4.len()
    }

    /// Nearest hit of `origin + t·dir` with `0 ≤ t < t_max`.
    pub fn closest(&self, origin: Vec3, dir: Vec3, t_max: f32) -> Option<BvhHit> {
        if self.depth4 * 3 < SMALL_STACK_SIZE {
            self.traverse::<false, SMALL_STACK_SIZE>(origin, dir, t_max)
        } else {
            self.traverse::<false, STACK4_SIZE>(origin, dir, t_max)
        }
    }

    /// Whether any triangle is hit with `0 ≤ t < t_max` (stops at the first one found).
    pub fn any_hit(&self, origin: Vec3, dir: Vec3, t_max: f32) -> bool {
        if self.depth4 * 3 < SMALL_STACK_SIZE {
            self.traverse::<true, SMALL_STACK_SIZE>(origin, dir, t_max).is_some()
        } else {
            self.traverse::<true, STACK4_SIZE>(origin, dir, t_max).is_some()
        }
    }

    #[inline(always)]
    /// Traversal with a stack of `STACK` entries, which must exceed `3 × depth4` (the stack holds
    /// at most three entries per level of the current path).
    fn traverse<const ANY: bool, const STACK: usize>(&self, origin: Vec3, dir: Vec3, t_max: f32) -> Option<BvhHit> {
        if t_max.is_nan() || t_max <= 0.0 || !origin.is_finite() || !dir.is_finite() || self.tris.is_empty() {
            return None;
        }
        let (o, d) = (origin.to_array(), dir.to_array());
        let inv = inverse_direction(dir);
        // Near/far plane rows of `Node4::b` per axis, chosen once by the direction's signs.
        let nx = if inv[0] >= 0.0 { 0 } else { 3 };
        let ny = if inv[1] >= 0.0 { 1 } else { 4 };
        let nz = if inv[2] >= 0.0 { 2 } else { 5 };
        let (fx, fy, fz) = (3 - nx, 5 - ny, 7 - nz);
        let mut best_t = t_max;
        let mut best: Option<(usize, usize, f32, f32)> = None;
        // Entries (child, block count, entry distance); at most 3 per level.
        let mut stack = [(0u32, 0u32, 0.0f32); STACK];
        let mut sp = 0usize;
        let (mut child, mut count) = (0u32, 0u32);
        loop {
            if count > 0 {
                let first = child as usize;
                for k in first..first + count as usize {
                    if let Some((lane, t, u, v)) = self.tris[k].intersect(o, d, best_t) {
                        best_t = t;
                        best = Some((k, lane, u, v));
                        if ANY {
                            return self.hit(best_t, best);
                        }
                    }
                }
            } else {
                let node = &self.nodes4[child as usize];
                // Slab test of the four children at once, written lane-wise on plain arrays so that it
                // compiles to packed SSE. Unused lanes hold inverted boxes that never pass.
                let x0 = slab(&node.b[nx], o[0], inv[0]);
                let x1 = slab(&node.b[fx], o[0], inv[0]);
                let y0 = slab(&node.b[ny], o[1], inv[1]);
                let y1 = slab(&node.b[fy], o[1], inv[1]);
                let z0 = slab(&node.b[nz], o[2], inv[2]);
                let z1 = slab(&node.b[fz], o[2], inv[2]);
                let t_near = vmax(vmax(x0, y0), vmax(z0, [0.0; 4]));
                let t_far = vmin(vmin(vmin(x1, y1), z1), [best_t; 4]);
                let t_far =
                    [t_far[0] * SLAB_WIDEN, t_far[1] * SLAB_WIDEN, t_far[2] * SLAB_WIDEN, t_far[3] * SLAB_WIDEN];
                // Hit children sorted by entry distance (insertion sort of at most four).
                let mut hits = [(0.0f32, 0u32, 0u32); 4];
                let mut n_hits = 0;
                for i in 0..4 {
                    if t_near[i] <= t_far[i] {
                        let mut j = n_hits;
                        while j > 0 && hits[j - 1].0 > t_near[i] {
                            hits[j] = hits[j - 1];
                            j -= 1;
                        }
                        hits[j] = (t_near[i], node.child[i], node.count[i]);
                        n_hits += 1;
                    }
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

    /// Collapses the binary hierarchy into 4-wide nodes: each 4-wide node takes the children of
    /// a binary node, repeatedly opening the inner child of largest area until it has four.
    /// Returns the nodes and the depth (levels of 4-wide nodes).
    fn collapse(bin: &[Node], leaf: &mut impl FnMut(u32, u32) -> (u32, u32)) -> (Vec<Node4>, usize) {
        // Unused lanes: min = +1e30, max = −1e30, so their entry distance always exceeds their exit
        // (finite values: no NaN even with the 1e30 inverse of a zero direction component).
        let empty = Node4 {
            b: [[1e30; 4], [1e30; 4], [1e30; 4], [-1e30; 4], [-1e30; 4], [-1e30; 4]],
            child: [0; 4],
            count: [0; 4],
        };
        let mut out = vec![empty];
        let Some(root) = bin.first() else { return (out, 1) };
        if root.count > 0 {
            let mut node = empty;
            node.set(0, root);
            (node.child[0], node.count[0]) = leaf(root.first, root.count);
            out[0] = node;
            return (out, 1);
        }
        let area = |n: &Node| {
            let e = [n.max[0] - n.min[0], n.max[1] - n.min[1], n.max[2] - n.min[2]];
            e[0] * e[1] + e[1] * e[2] + e[2] * e[0]
        };
        let mut work = vec![(0usize, 0usize, 1usize)]; // (binary inner node, 4-wide node, depth)
        let mut depth = 1;
        while let Some((b, o, level)) = work.pop() {
            depth = depth.max(level);
            let first = bin[b].first as usize;
            let mut kids = [first, first + 1, 0, 0];
            let mut n = 2;
            while n < 4 {
                let open = (0..n)
                    .filter(|&i| bin[kids[i]].count == 0)
                    .max_by(|&i, &j| area(&bin[kids[i]]).total_cmp(&area(&bin[kids[j]])));
                let Some(i) = open else { break };
                let f = bin[kids[i]].first as usize;
                kids[i] = f;
                kids[n] = f + 1;
                n += 1;
            }
            let mut node = empty;
            for (lane, &k) in kids[..n].iter().enumerate() {
                node.set(lane, &bin[k]);
                if bin[k].count > 0 {
                    (node.child[lane], node.count[lane]) = leaf(bin[k].first, bin[k].count);
                } else {
                    node.child[lane] = out.len() as u32;
                    work.push((k, out.len(), level + 1));
                    out.push(empty);
                }
            }
            out[o] = node;
        }
        (out, depth)
    }

    fn hit(&self, t: f32, best: Option<(usize, usize, f32, f32)>) -> Option<BvhHit> {
        let (k, lane, u, v) = best?;
        let block = self.tris.get(k)?;
        let normal = Vec3::new(block.n[0][lane], block.n[1][lane], block.n[2][lane]);
        Some(BvhHit { t, triangle: *self.ids.get(k)?.get(lane)?, u, v, normal })
    }
}
