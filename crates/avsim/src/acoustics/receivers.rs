//! A uniform hash grid over receiver spheres in the horizontal (x, z) plane, and the segment walk
//! that finds every sphere a ray segment crosses.
//!
//! Receivers are usually navigation-grid nodes (a regular x/z lattice at ear height), so a 2D grid
//! with cells of twice the sphere radius holds each sphere in at most four cells and a segment
//! visits about `length / cell` cells. Spheres at other heights (several floors) share cells; the
//! exact 3D test sorts them out.

use crate::math::Vec3;

/// Receiver spheres indexed by an x/z grid (compressed-row storage: cell → receiver ids).
pub struct ReceiverGrid {
    positions: Vec<Vec3>,
    radius: f32,
    origin: [f32; 2],
    cell: f32,
    dims: [usize; 2],
    cell_start: Vec<u32>,
    items: Vec<u32>,
    /// Lowest and highest receiver centre height (y) in metres.
    y_range: [f32; 2],
}

/// One receiver sphere crossed by a segment.
#[derive(Clone, Copy, Debug)]
pub struct Crossing {
    /// Receiver index.
    pub receiver: u32,
    /// Distance along the segment of the point closest to the sphere centre, in metres.
    pub t_closest: f32,
    /// Length of the chord through the sphere (clipped to the segment), in metres.
    pub chord: f32,
}

impl ReceiverGrid {
    /// Builds the grid over `positions` (finite, checked by the caller) with spheres of `radius` m.
    pub fn new(positions: &[Vec3], radius: f32) -> Self {
        let cell = (2.0 * radius).max(1e-3);
        let (mut lo, mut hi) = ([f32::INFINITY; 2], [f32::NEG_INFINITY; 2]);
        for p in positions {
            lo = [lo[0].min(p.x - radius), lo[1].min(p.z - radius)];
            hi = [hi[0].max(p.x + radius), hi[1].max(p.z + radius)];
        }
        if positions.is_empty() {
            lo = [0.0; 2];
            hi = [0.0; 2];
        }
        let dims =
            [((hi[0] - lo[0]) / cell).ceil().max(1.0) as usize, ((hi[1] - lo[1]) / cell).ceil().max(1.0) as usize];
        let num_cells = dims[0] * dims[1];
        let mut counts = vec![0u32; num_cells + 1];
        let cells_of = |p: &Vec3| {
            let x0 = (((p.x - radius - lo[0]) / cell).floor().max(0.0) as usize).min(dims[0] - 1);
            let x1 = (((p.x + radius - lo[0]) / cell).floor().max(0.0) as usize).min(dims[0] - 1);
            let z0 = (((p.z - radius - lo[1]) / cell).floor().max(0.0) as usize).min(dims[1] - 1);
            let z1 = (((p.z + radius - lo[1]) / cell).floor().max(0.0) as usize).min(dims[1] - 1);
            (x0, x1, z0, z1)
        };
        for p in positions {
            let (x0, x1, z0, z1) = cells_of(p);
            for z in z0..=z1 {
                for x in x0..=x1 {
                    counts[z * dims[0] + x + 1] += 1;
                }
            }
        }
        for i in 1..counts.len() {
            counts[i] += counts[i - 1];
        }
        let mut fill = counts.clone();
        let mut items = vec![0u32; counts[num_cells] as usize];
        for (i, p) in positions.iter().enumerate() {
            let (x0, x1, z0, z1) = cells_of(p);
            for z in z0..=z1 {
                for x in x0..=x1 {
                    let c = z * dims[0] + x;
                    items[fill[c] as usize] = i as u32;
                    fill[c] += 1;
                }
            }
        }
        let y_range = positions.iter().fold([f32::INFINITY, f32::NEG_INFINITY], |[a, b], p| [a.min(p.y), b.max(p.y)]);
        ReceiverGrid {
            positions: positions.to_vec(),
            radius,
            origin: lo,
            cell,
            dims,
            cell_start: counts,
            items,
            y_range,
        }
    }

    /// Sphere radius in metres.
    pub fn radius(&self) -> f32 {
        self.radius
    }

    /// Calls `visit` once for every sphere crossed by the segment `origin + t·dir`, `0 ≤ t ≤ length`
    /// (`dir` unit length). Walks the grid cells along the segment (Amanatides–Woo); a sphere found in
    /// several cells is reported only from the cell holding its chord's midpoint.
    pub fn for_each_crossing(&self, origin: Vec3, dir: Vec3, length: f32, mut visit: impl FnMut(Crossing)) {
        let r2 = self.radius * self.radius;
        let (ox, oz) = (origin.x - self.origin[0], origin.z - self.origin[1]);
        let (dx, dz) = (dir.x, dir.z);
        let extent = [self.dims[0] as f32 * self.cell, self.dims[1] as f32 * self.cell];
        // Clip the segment to the grid rectangle (slab test in x and z).
        let (mut t0, mut t1) = (0.0f32, length);
        for (o, d, e) in [(ox, dx, extent[0]), (oz, dz, extent[1])] {
            if d.abs() < 1e-12 {
                if o < 0.0 || o >= e {
                    return;
                }
            } else {
                let (a, b) = ((0.0 - o) / d, (e - o) / d);
                t0 = t0.max(a.min(b));
                t1 = t1.min(a.max(b));
            }
        }
        // …and to the horizontal slab holding every sphere (receivers usually share one ear height,
        // so steep segments only walk the few cells where they pass through it).
        let (ylo, yhi) = (self.y_range[0] - self.radius, self.y_range[1] + self.radius);
        if dir.y.abs() < 1e-12 {
            if origin.y < ylo || origin.y > yhi {
                return;
            }
        } else {
            let (a, b) = ((ylo - origin.y) / dir.y, (yhi - origin.y) / dir.y);
            t0 = t0.max(a.min(b));
            t1 = t1.min(a.max(b));
        }
        if t0 > t1 {
            return;
        }
        let start = [ox + dx * t0, oz + dz * t0];
        let mut ix = ((start[0] / self.cell).floor().max(0.0) as usize).min(self.dims[0] - 1);
        let mut iz = ((start[1] / self.cell).floor().max(0.0) as usize).min(self.dims[1] - 1);
        let step_x: isize = if dx > 0.0 { 1 } else { -1 };
        let step_z: isize = if dz > 0.0 { 1 } else { -1 };
        let next_boundary = |i: usize, d: f32, o: f32| -> f32 {
            if d.abs() < 1e-12 {
                return f32::INFINITY;
            }
            let b = if d > 0.0 { (i + 1) as f32 * self.cell } else { i as f32 * self.cell };
            (b - o) / d
        };
        let mut t_max_x = next_boundary(ix, dx, ox);
        let mut t_max_z = next_boundary(iz, dz, oz);
        let t_delta_x = if dx.abs() < 1e-12 { f32::INFINITY } else { self.cell / dx.abs() };
        let t_delta_z = if dz.abs() < 1e-12 { f32::INFINITY } else { self.cell / dz.abs() };
        let mut t_enter = t0;
        loop {
            let t_exit = t_max_x.min(t_max_z).min(t1);
            let c = iz * self.dims[0] + ix;
            let (a, b) = (self.cell_start[c] as usize, self.cell_start[c + 1] as usize);
            for &id in &self.items[a..b] {
                let p = self.positions[id as usize];
                let rel = p - origin;
                let tc = rel.dot(dir);
                let d2 = rel.length_squared() - tc * tc;
                if d2 >= r2 {
                    continue;
                }
                let half = (r2 - d2).sqrt();
                let (c0, c1) = ((tc - half).max(0.0), (tc + half).min(length));
                if c1 <= c0 {
                    continue;
                }
                let mid = 0.5 * (c0 + c1);
                let last = t_exit >= t1;
                if mid >= t_enter && (mid < t_exit || (last && mid <= t_exit)) {
                    visit(Crossing { receiver: id, t_closest: tc.clamp(0.0, length), chord: c1 - c0 });
                }
            }
            if t_exit >= t1 {
                return;
            }
            t_enter = t_exit;
            if t_max_x < t_max_z {
                let n = ix as isize + step_x;
                if n < 0 || n as usize >= self.dims[0] {
                    return;
                }
                ix = n as usize;
                t_max_x += t_delta_x;
            } else {
                let n = iz as isize + step_z;
                if n < 0 || n as usize >= self.dims[1] {
                    return;
                }
                iz = n as usize;
                t_max_z += t_delta_z;
            }
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use rand::{RngExt, SeedableRng};

    /// The grid walk finds exactly the spheres a brute-force test finds, each once.
    #[test]
    fn grid_walk_matches_brute_force_on_random_segments() {
        let mut positions = Vec::new();
        for i in 0..12 {
            for j in 0..10 {
                positions.push(Vec3::new(0.3 + 0.5 * i as f32, 1.25 + 0.1 * (j % 3) as f32, 0.2 + 0.5 * j as f32));
            }
        }
        let grid = ReceiverGrid::new(&positions, 0.3);
        let mut rng = rand_chacha::ChaCha8Rng::seed_from_u64(7);
        for _ in 0..2000 {
            let o =
                Vec3::new(rng.random::<f32>() * 8.0 - 1.0, rng.random::<f32>() * 3.0, rng.random::<f32>() * 7.0 - 1.0);
            let d =
                Vec3::new(rng.random::<f32>() - 0.5, rng.random::<f32>() - 0.5, rng.random::<f32>() - 0.5).normalize();
            let len = rng.random::<f32>() * 6.0;
            let mut found = Vec::new();
            grid.for_each_crossing(o, d, len, |c| found.push(c.receiver));
            found.sort();
            let mut expected = Vec::new();
            for (i, p) in positions.iter().enumerate() {
                let rel = *p - o;
                let tc = rel.dot(d);
                let d2 = rel.length_squared() - tc * tc;
                if d2 < 0.09 {
                    let half = (0.09 - d2).sqrt();
                    if (tc + half).min(len) > (tc - half).max(0.0) {
                        expected.push(i as u32);
                    }
                }
            }
            assert_eq!(found, expected, "segment {o:?} {d:?} {len}");
        }
    }
}
