//! Ray queries against a scene mesh: the one place that knows how rays meet triangles.
//!
//! Rendering, the navigation graph's floor probes and the acoustic tracer all go through
//! [`RayMesh`], so a faster traversal here speeds up everything at once.

use super::mesh::TriangleMesh;
use crate::error::{Error, Result};
use crate::math::Vec3;
use parry3d::query::{Ray, RayCast};
use parry3d::shape::TriMesh;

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

/// A triangle mesh prepared for ray queries (a bounding volume hierarchy).
pub struct RayMesh {
    trimesh: TriMesh,
}

impl RayMesh {
    /// Builds the acceleration structure. The mesh must be valid ([`TriangleMesh::validate`]).
    pub fn new(mesh: &TriangleMesh) -> Result<Self> {
        mesh.validate()?;
        let trimesh = TriMesh::new(mesh.positions.clone(), mesh.triangles.clone())
            .map_err(|e| Error::InvalidMesh(format!("cannot build the ray structure: {e:?}")))?;
        Ok(RayMesh { trimesh })
    }

    /// The parry3d shape, for shape queries (agent clearance) that are not rays.
    pub fn trimesh(&self) -> &TriMesh {
        &self.trimesh
    }

    /// Nearest hit of the ray `origin + t·dir`, `0 ≤ t ≤ max_distance`; `dir` must be unit length.
    pub fn cast(&self, origin: Vec3, dir: Vec3, max_distance: f32) -> Option<RayHit> {
        let ray = Ray::new(origin, dir);
        let hit = self.trimesh.cast_local_ray_and_get_normal(&ray, max_distance, false)?;
        let triangle = hit.feature.unwrap_face();
        let triangle = triangle % self.trimesh.indices().len() as u32;
        let mut normal = hit.normal;
        if normal.dot(dir) > 0.0 {
            normal = -normal;
        }
        Some(RayHit { distance: hit.time_of_impact, triangle, normal })
    }

    /// Whether anything lies on the segment from `from` to `to` (exclusive of the end points
    /// by `epsilon` metres) — a visibility test.
    pub fn occluded(&self, from: Vec3, to: Vec3, epsilon: f32) -> bool {
        let delta = to - from;
        let length = delta.length();
        if length <= 2.0 * epsilon {
            return false;
        }
        let dir = delta / length;
        let ray = Ray::new(from + dir * epsilon, dir);
        self.trimesh.intersects_local_ray(&ray, length - 2.0 * epsilon)
    }
}
