//! The wide data of the hierarchy: nodes with SoA child bounds, the slab test over all of a
//! node's boxes at once, and blocks of four precomputed triangles with their four-lane test.

use crate::math::Vec3;

/// Tolerance on barycentric coordinates (watertight enough for shared edges).
const BARY_EPS: f32 = 1e-6;

/// One flattened node: bounds, and either the first child (inner, `count == 0`) or the first
/// triangle of a leaf (`count > 0`).
#[derive(Clone, Copy, Debug)]
#[repr(C)]
pub(super) struct Node {
    pub(super) min: [f32; 3],
    pub(super) first: u32,
    pub(super) max: [f32; 3],
    pub(super) count: u32,
}

/// Children per wide node: eight boxes are one 256-bit slab test, and the tree is a third as
/// deep as a binary one (8-wide nodes traced random rays 13 % faster than 4-wide ones).
pub(super) const ARITY: usize = 8;

/// A wide node: bounds of up to [`ARITY`] children in SoA rows `[min x, min y, min z, max x,
/// max y, max z]`, and per child either an inner node index (`count == 0`) or a leaf's first
/// block and number of 4-triangle blocks. Used lanes come first; unused ones hold inverted boxes
/// that never pass and `child == count == 0` (node 0 is the root, never a child). 256 bytes,
/// cache-line aligned.
#[derive(Clone, Copy, Debug)]
#[repr(C, align(64))]
pub(super) struct WideNode {
    pub(super) b: [[f32; ARITY]; 6],
    pub(super) child: [u32; ARITY],
    pub(super) count: [u32; ARITY],
}

impl WideNode {
    /// Whether `lane` holds a child (used lanes come first).
    #[inline(always)]
    pub(super) fn is_used(&self, lane: usize) -> bool {
        self.child[lane] != 0 || self.count[lane] != 0
    }

    pub(super) fn set(&mut self, lane: usize, n: &Node) {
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
pub(super) fn slab(b: &[f32; ARITY], o: f32, inv: f32) -> [f32; ARITY] {
    std::array::from_fn(|i| (b[i] - o) * inv)
}

#[inline(always)]
pub(super) fn vmax(a: [f32; ARITY], b: [f32; ARITY]) -> [f32; ARITY] {
    std::array::from_fn(|i| fmax(a[i], b[i]))
}

#[inline(always)]
pub(super) fn vmin(a: [f32; ARITY], b: [f32; ARITY]) -> [f32; ARITY] {
    std::array::from_fn(|i| fmin(a[i], b[i]))
}

/// The lanes `0..N` where `pick` holds, as a bit mask (compiles to one packed compare).
#[inline(always)]
pub(super) fn lane_bits<const N: usize>(pick: impl Fn(usize) -> bool) -> u32 {
    let mut bits = 0u32;
    for lane in 0..N {
        bits |= (pick(lane) as u32) << lane;
    }
    bits
}

/// Max/min by comparison: one instruction each (`f32::max` also orders NaN, which costs more);
/// the slab test produces no NaN because inverse directions are finite.
#[inline(always)]
pub(super) fn fmax(a: f32, b: f32) -> f32 {
    if a > b {
        a
    } else {
        b
    }
}

#[inline(always)]
pub(super) fn fmin(a: f32, b: f32) -> f32 {
    if a < b {
        a
    } else {
        b
    }
}

/// Whether a solved `(t, u, v)` is a hit: in front of the origin and inside the triangle (within
/// the barycentric tolerance). Comparisons are false for NaN (parallel or degenerate), so those miss.
#[inline(always)]
pub(super) fn is_inside(t: f32, u: f32, v: f32) -> bool {
    t >= 0.0 && u >= -BARY_EPS && v >= -BARY_EPS && u + v <= 1.0 + BARY_EPS
}

/// Whether a hit at `t` on triangle `id` (mesh index) replaces the best one (`best_t`, `best_id`):
/// nearer, or as near and later in the mesh (details are laid over the structure they sit on).
/// `best_id` is `u32::MAX` until a first hit, so `t_max` itself never counts.
#[inline(always)]
pub(super) fn beats(t: f32, id: u32, best_t: f32, best_id: u32) -> bool {
    t < best_t || (t == best_t && id > best_id)
}

/// Four precomputed triangles in SoA rows: `v0` (x, y, z), `e1 = v1 - v0`, `e2 = v2 - v0`,
/// `n = e1 × e2`. Unused lanes have `n = 0` and never hit.
#[derive(Clone, Copy, Debug, Default)]
pub(super) struct Tri4 {
    pub(super) v0: [[f32; 4]; 3],
    pub(super) e1: [[f32; 4]; 3],
    pub(super) e2: [[f32; 4]; 3],
    pub(super) n: [[f32; 4]; 3],
}

impl Tri4 {
    pub(super) fn set(&mut self, lane: usize, a: Vec3, b: Vec3, c: Vec3) {
        let (e1, e2) = (b - a, c - a);
        let n = e1.cross(e2);
        for k in 0..3 {
            self.v0[k][lane] = a[k];
            self.e1[k][lane] = e1[k];
            self.e2[k][lane] = e2[k];
            self.n[k][lane] = n[k];
        }
    }

    /// `s = o − v0` of lane `i` for a ray from `o`, and `s · n` (both depend on the origin only,
    /// so a packet from one origin computes them once per triangle).
    #[inline(always)]
    pub(super) fn offset(&self, i: usize, o: [f32; 3]) -> ([f32; 3], f32) {
        let s = [o[0] - self.v0[0][i], o[1] - self.v0[1][i], o[2] - self.v0[2][i]];
        (s, s[0] * self.n[0][i] + s[1] * self.n[1][i] + s[2] * self.n[2][i])
    }

    /// `(t, u, v)` of direction `d` against lane `i`, given that lane's [`Tri4::offset`]: solves
    /// `o + t·d = v0 + u·e1 + v·e2` by Cramer's rule with `den = d·n`, `q = d × s`:
    /// `t = -(s·n)/den`, `u = (e2·q)/den`, `v = -(e1·q)/den`. NaN where `den = 0`.
    #[inline(always)]
    pub(super) fn solve(&self, i: usize, (s, s_dot_n): ([f32; 3], f32), d: [f32; 3]) -> (f32, f32, f32) {
        let den = d[0] * self.n[0][i] + d[1] * self.n[1][i] + d[2] * self.n[2][i];
        let q = [d[1] * s[2] - d[2] * s[1], d[2] * s[0] - d[0] * s[2], d[0] * s[1] - d[1] * s[0]];
        let inv = 1.0 / den;
        let t = -s_dot_n * inv;
        let u = (self.e2[0][i] * q[0] + self.e2[1][i] * q[1] + self.e2[2][i] * q[2]) * inv;
        let v = -(self.e1[0][i] * q[0] + self.e1[1][i] * q[1] + self.e1[2][i] * q[2]) * inv;
        (t, u, v)
    }

    /// Ray against the four triangles at once: the nearest `(lane, t, u, v)` with `0 ≤ t ≤ t_max`
    /// (the highest lane on ties). Branch-free over plain arrays so the lanes auto-vectorise.
    #[inline(always)]
    pub(super) fn intersect(&self, o: [f32; 3], d: [f32; 3], t_max: f32) -> Option<(usize, f32, f32, f32)> {
        let mut t = [f32::INFINITY; 4];
        let mut u = [0.0f32; 4];
        let mut v = [0.0f32; 4];
        for i in 0..4 {
            let (ti, ui, vi) = self.solve(i, self.offset(i, o), d);
            let ok = is_inside(ti, ui, vi) && ti <= t_max;
            t[i] = if ok { ti } else { f32::INFINITY };
            u[i] = ui;
            v[i] = vi;
        }
        let mut best = 0;
        for i in 1..4 {
            if t[i] <= t[best] {
                best = i;
            }
        }
        (t[best] <= t_max).then(|| (best, t[best], u[best], v[best]))
    }
}
