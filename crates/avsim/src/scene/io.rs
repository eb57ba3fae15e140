//! Scenes from and to mesh files (OBJ, PLY, glTF/GLB; see [`crate::geometry::io`]).

use super::{Scene, SceneSource};
use crate::error::Result;
use crate::geometry::{io, UpAxis};
use std::path::Path;

impl Scene {
    /// Loads a scene from a mesh file (`.obj`, `.ply`, `.gltf`, `.glb`), rotating it so that
    /// `up_axis` becomes +y. The scene has no room metadata.
    ///
    /// # Errors
    /// See [`io::load_mesh`]: [`crate::Error::Io`] for an unreadable file, [`crate::Error::Format`]
    /// for malformed content, [`crate::Error::InvalidMesh`] for an unusable mesh.
    pub fn from_file(path: impl AsRef<Path>, up_axis: UpAxis) -> Result<Scene> {
        let path = path.as_ref();
        let mesh = io::load_mesh(path, up_axis)?;
        Scene::from_mesh(mesh, SceneSource::File(path.to_path_buf()), Vec::new())
    }

    /// Writes the scene mesh to `path` as OBJ (+ `.mtl` beside it) or binary PLY, by extension;
    /// material names and colours are kept (see [`io::save_mesh`]).
    pub fn export(&self, path: impl AsRef<Path>) -> Result<()> {
        io::save_mesh(&self.mesh, path.as_ref())
    }
}
