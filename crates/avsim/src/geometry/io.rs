//! Mesh files: [`load_mesh`] reads OBJ (+MTL), PLY (ASCII and binary) and glTF/GLB, and
//! [`save_mesh`] writes OBJ (+MTL) and binary PLY, choosing the format from the file extension.
//!
//! Every loader returns a mesh in metres, y up, that passed [`TriangleMesh::validate`]. Material
//! names survive a round trip; a name that matches a [`MaterialKind`](super::MaterialKind)
//! (`"carpet"`, or Blender's `"carpet.001"`) gets that kind's acoustic data with the file's colour.
//!
//! This file only dispatches by extension; what the format readers and writers share lives in
//! [`super::formats`], which they import instead of this file.

use super::mesh::{TriangleMesh, UpAxis};
use super::{gltf, obj, ply};
use crate::error::{Error, Result};
use std::path::Path;

pub use super::formats::{material_for, DEFAULT_ALBEDO, DEFAULT_MATERIAL_NAME};

/// The formats [`load_mesh`] understands, by extension.
const LOADABLE: &str = "expected .obj, .ply, .gltf or .glb";

/// Loads a triangle mesh from an OBJ, PLY, glTF or GLB file (chosen by extension, any case),
/// rotates it so that `up_axis` becomes +y, and validates it.
///
/// # Errors
/// [`Error::Io`] when the file cannot be read, [`Error::Format`] when its content is malformed
/// (with the line, element or byte offset), [`Error::InvalidMesh`] when it parses but holds no
/// triangles, non-finite vertices or bad indices, [`Error::InvalidArgument`] for an unknown
/// extension.
pub fn load_mesh(path: &Path, up_axis: UpAxis) -> Result<TriangleMesh> {
    let ext = extension(path);
    let parse: fn(&[u8], &Path) -> Result<TriangleMesh> = match ext.as_str() {
        "obj" => obj::parse_obj,
        "ply" => ply::parse_ply,
        "gltf" | "glb" => gltf::parse_gltf,
        _ => return Err(unsupported_extension(path, &ext, LOADABLE)),
    };
    let bytes = std::fs::read(path).map_err(|e| Error::io(path, e))?;
    let mut mesh = parse(&bytes, path)?;
    mesh.apply_up_axis(up_axis);
    mesh.validate().map_err(|e| match e {
        Error::InvalidMesh(m) => Error::InvalidMesh(format!("'{}': {m}", path.display())),
        other => other,
    })?;
    Ok(mesh)
}

/// Saves `mesh` as OBJ (with an `.mtl` of the same stem beside it holding each material's `Kd`)
/// or as binary little-endian PLY (vertex colours, plus avsim comments and a per-face
/// `material_index` that keep the material names), chosen by the extension of `path`.
///
/// # Errors
/// [`Error::InvalidMesh`] when the mesh fails [`TriangleMesh::validate`], [`Error::Io`] when a
/// file cannot be written, [`Error::InvalidArgument`] for an extension other than `.obj`/`.ply`.
pub fn save_mesh(mesh: &TriangleMesh, path: &Path) -> Result<()> {
    let ext = extension(path);
    if ext != "obj" && ext != "ply" {
        return Err(unsupported_extension(path, &ext, "expected .obj or .ply"));
    }
    mesh.validate()?;
    match ext.as_str() {
        "obj" => obj::write_obj(mesh, path),
        _ => ply::write_ply(mesh, path),
    }
}

/// The lower-case extension of `path`, empty when it has none.
fn extension(path: &Path) -> String {
    path.extension().map(|e| e.to_string_lossy().to_ascii_lowercase()).unwrap_or_default()
}

fn unsupported_extension(path: &Path, ext: &str, expected: &str) -> Error {
    let shown = if ext.is_empty() { "no extension".to_string() } else { format!("extension '.{ext}'") };
    Error::invalid("path", format!("'{}'", path.display()), format!("unsupported {shown}: {expected}"))
}
