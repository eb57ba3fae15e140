//! Triangle meshes with materials, ray queries, and file formats (OBJ, PLY, glTF).

pub mod bvh;
pub mod formats;
pub mod gltf;
pub mod io;
pub mod material;
pub mod mesh;
pub mod obj;
pub mod ply;
pub mod raycast;

pub use bvh::{Bvh, BvhHit, PACKET_RAYS};
pub use io::{load_mesh, save_mesh};
pub use material::{Material, MaterialKind, SurfacePattern, BAND_1KHZ, BAND_CENTERS_HZ, NUM_BANDS};
pub use mesh::{TriangleMesh, UpAxis};
pub use raycast::{RayHit, RayHitUv, RayMesh};
