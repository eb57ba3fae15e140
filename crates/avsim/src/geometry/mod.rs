//! Triangle meshes with materials, ray queries, and file formats (OBJ, PLY, glTF).

pub mod bvh;
pub mod material;
pub mod mesh;
pub mod raycast;

pub use bvh::{Bvh, BvhHit};
pub use material::{Material, MaterialKind, SurfacePattern, BAND_CENTERS_HZ, NUM_BANDS};
pub use mesh::{TriangleMesh, UpAxis};
pub use raycast::{RayHit, RayHitUv, RayMesh};
