//! Ray queries against a scene mesh: the one place that knows how rays meet triangles.
//!
//! Rendering, the navigation graph's floor probes and the acoustic tracer all go through
//! [`RayMesh`], so a faster traversal here speeds up everything at once. Rays go through our own
//! [`Bvh`] (binned SAH, flattened nodes, precomputed triangles); a parry3d [`TriMesh`] is kept
//! beside it for shape queries (agent clearance) that are not rays.
//!
//! Hits at any distance `t ≥ 0` are reported, so an origin lying on a surface may report that
//! surface at `t ≈ 0`: when re-casting from a hit point, offset the origin by a small epsilon
//! along the normal (or along the ray).

use super::bvh::{Bvh, BvhHit, PACKET_RAYS};
use super::mesh::TriangleMesh;
use crate::error::{Error, Result};
use crate::math::Vec3;
use parry3d::shape::TriMesh;
use rayon::prelude::*;

/// The nearest intersection of a ray with the mesh.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct RayHit {
    /// Distance along the (unit) ray direction, in metres.
    pub distance: f32,
    /// Index of the triangle that was hit.
    pub triangle: u32,
    /// Unit geometric normal of that triangle, facing the ray origin.
    pub normal: Vec3,
}

/// A hit with the barycentric coordinates of the hit point (for interpolating vertex data).
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct RayHitUv {
    /// The hit itself.
    pub hit: RayHit,
    /// Barycentric weights `(w0, w1, w2)` of the triangle's three vertices (sum 1, each ≥ −1e-6).
    pub barycentric: [f32; 3],
}

/// A triangle mesh prepared for ray queries (a bounding volume hierarchy).
pub struct RayMesh {
    bvh: Bvh,
    trimesh: TriMesh,
}

impl RayMesh {
    /// Builds the acceleration structure. The mesh must be valid ([`TriangleMesh::validate`]).
    pub fn new(mesh: &TriangleMesh) -> Result<Self> {
        mesh.validate()?;
        let bvh = Bvh::build(&mesh.positions, &mesh.triangles);
        let trimesh = TriMesh::new(mesh.positions.clone(), mesh.triangles.clone())
            .map_err(|e| Error::InvalidMesh(format!("cannot build the ray structure: {e:?}")))?;
        Ok(RayMesh { bvh, trimesh })
    }

    /// The parry3d shape, for shape queries (agent clearance) that are not rays.
    pub fn trimesh(&self) -> &TriMesh {
        &self.trimesh
    }

    /// The ray hierarchy itself.
    pub fn bvh(&self) -> &Bvh {
        &self.bvh
    }

    /// Nearest hit of the ray `origin + t·dir`, `0 ≤ t ≤ max_distance`; `dir` must be unit length.
    pub fn cast(&self, origin: Vec3, dir: Vec3, max_distance: f32) -> Option<RayHit> {
        self.cast_uv(origin, dir, max_distance).map(|h| h.hit)
    }

    /// Like [`RayMesh::cast`], also returning the barycentric coordinates of the hit point.
    pub fn cast_uv(&self, origin: Vec3, dir: Vec3, max_distance: f32) -> Option<RayHitUv> {
        // `closest` excludes t_max itself; widen by one ulp so `t == max_distance` counts.
        self.bvh.closest(origin, dir, next_up(max_distance)).map(|h| facing(h, dir))
    }

    /// Like [`RayMesh::cast_uv`] for the first `len` of up to [`PACKET_RAYS`] rays from one
    /// origin (the pixels of a camera tile), traversed together: the same hits ray by ray, for
    /// less work when the rays are coherent. Lanes from `len` on report `None`.
    pub fn cast_uv_packet(
        &self,
        origin: Vec3,
        dirs: &[Vec3; PACKET_RAYS],
        len: usize,
        max_distance: f32,
    ) -> [Option<RayHitUv>; PACKET_RAYS] {
        let t_max = std::array::from_fn(|r| if r < len { next_up(max_distance) } else { 0.0 });
        let hits = self.bvh.closest_packet(origin, dirs, &t_max);
        std::array::from_fn(|r| hits[r].map(|h| facing(h, dirs[r])))
    }

    /// Whether anything lies on the segment from `from` to `to` (exclusive of the end points
    /// by `epsilon` metres) — a visibility test. Stops at the first blocker found.
    pub fn occluded(&self, from: Vec3, to: Vec3, epsilon: f32) -> bool {
        let delta = to - from;
        let length = delta.length();
        if length.is_nan() || length <= 2.0 * epsilon {
            return false;
        }
        let dir = delta / length;
        self.bvh.any_hit(from + dir * epsilon, dir, length - 2.0 * epsilon)
    }

    /// Hit distances of a batch of rays (metres; `f32::INFINITY` for a miss), written to `out`.
    ///
    /// `origins` and `dirs` hold one ray each (directions unit length); all three slices must have
    /// the same length. `num_threads = 1` runs on the calling thread; more use a dedicated rayon
    /// pool of that size (a benchmark and test hook, so rays/s can be measured per core).
    pub fn cast_distances(
        &self,
        origins: &[[f32; 3]],
        dirs: &[[f32; 3]],
        max_distance: f32,
        num_threads: usize,
        out: &mut [f32],
    ) -> Result<()> {
        if origins.len() != dirs.len() || out.len() != dirs.len() {
            return Err(Error::invalid(
                "dirs",
                format!("{} rays", dirs.len()),
                format!("expected as many directions as origins ({}) and outputs ({})", origins.len(), out.len()),
            ));
        }
        if num_threads == 0 || num_threads > 1024 {
            return Err(Error::invalid("num_threads", num_threads, "expected 1 to 1024 threads"));
        }
        const CHUNK: usize = 256 * PACKET_RAYS;
        let t_max = next_up(max_distance);
        // Straight to the hierarchy: the distance is all we need (no normal to normalise). Runs
        // of rays that share an origin and nearly a direction (camera pixels) go as packets.
        let run = |o: &[[f32; 3]], d: &[[f32; 3]], out: &mut [f32]| {
            for ((o, d), out) in o.chunks(PACKET_RAYS).zip(d.chunks(PACKET_RAYS)).zip(out.chunks_mut(PACKET_RAYS)) {
                if is_coherent(o, d) {
                    let mut dirs = [Vec3::ZERO; PACKET_RAYS];
                    let mut limits = [0.0; PACKET_RAYS];
                    for r in 0..d.len() {
                        (dirs[r], limits[r]) = (Vec3::from_array(d[r]), t_max);
                    }
                    let hits = self.bvh.closest_packet(Vec3::from_array(o[0]), &dirs, &limits);
                    for (out, h) in out.iter_mut().zip(hits) {
                        *out = h.map_or(f32::INFINITY, |h| h.t);
                    }
                } else {
                    for ((o, d), out) in o.iter().zip(d).zip(out.iter_mut()) {
                        let hit = self.bvh.closest(Vec3::from_array(*o), Vec3::from_array(*d), t_max);
                        *out = hit.map_or(f32::INFINITY, |h| h.t);
                    }
                }
            }
        };
        // In chunks on one thread too: a million rays in one run measured 8 % slower per ray.
        if num_threads == 1 {
            for ((out, o), d) in out.chunks_mut(CHUNK).zip(origins.chunks(CHUNK)).zip(dirs.chunks(CHUNK)) {
                run(o, d, out);
            }
            return Ok(());
        }
        let pool = rayon::ThreadPoolBuilder::new()
            .num_threads(num_threads)
            .build()
            .map_err(|e| Error::State(format!("cannot start {num_threads} threads: {e}")))?;
        pool.install(|| {
            out.par_chunks_mut(CHUNK)
                .zip(origins.par_chunks(CHUNK))
                .zip(dirs.par_chunks(CHUNK))
                .for_each(|((out, o), d)| run(o, d, out));
        });
        Ok(())
    }
}

/// The smallest cosine between a packet's first direction and any other for which
/// [`RayMesh::cast_distances`] traverses it as a packet (about 25°: a 4 × 4 tile of a 128-pixel,
/// 90° camera spans about 3°).
const PACKET_MIN_COS: f32 = 0.9;

/// Whether a run of rays is worth a packet: more than one ray, one origin, directions within
/// [`PACKET_MIN_COS`] of the first.
fn is_coherent(origins: &[[f32; 3]], dirs: &[[f32; 3]]) -> bool {
    let (Some(o0), Some(d0)) = (origins.first(), dirs.first()) else { return false };
    let d0 = Vec3::from_array(*d0);
    origins.len() > 1
        && origins.iter().all(|o| o.map(f32::to_bits) == o0.map(f32::to_bits))
        && dirs.iter().all(|d| Vec3::from_array(*d).dot(d0) >= PACKET_MIN_COS)
}

/// A hierarchy hit as a [`RayHitUv`]: unit normal turned to face the ray, barycentrics of all
/// three vertices.
fn facing(h: BvhHit, dir: Vec3) -> RayHitUv {
    let mut normal = h.normal.normalize_or_zero();
    if normal.dot(dir) > 0.0 {
        normal = -normal;
    }
    let hit = RayHit { distance: h.t, triangle: h.triangle, normal };
    RayHitUv { hit, barycentric: [1.0 - h.u - h.v, h.u, h.v] }
}

/// The smallest float above `x` (for positive finite `x`; other values unchanged).
fn next_up(x: f32) -> f32 {
    if x.is_finite() && x >= 0.0 {
        f32::from_bits(x.to_bits() + 1)
    } else {
        x
    }
}
