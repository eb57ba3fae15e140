//! Mesh files: [`load_mesh`] reads OBJ (+MTL), PLY (ASCII and binary) and glTF/GLB, and
//! [`save_mesh`] writes OBJ (+MTL) and binary PLY, choosing the format from the file extension.
//!
//! Every loader returns a mesh in metres, y up, that passed [`TriangleMesh::validate`]. Material
//! names survive a round trip; a name that matches a [`MaterialKind`] (`"carpet"`, or Blender's
//! `"carpet.001"`) gets that kind's acoustic data with the file's colour.

use super::material::{Material, MaterialKind};
use super::mesh::{TriangleMesh, UpAxis};
use super::{gltf, obj, ply};
use crate::error::{Error, Result};
use std::collections::HashMap;
use std::path::Path;

/// Albedo of surfaces whose file names no colour (linear RGB).
pub const DEFAULT_ALBEDO: [f32; 3] = [0.7, 0.7, 0.7];

/// Name of the material given to faces whose file names none.
pub const DEFAULT_MATERIAL_NAME: &str = "default";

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

/// Writes `bytes` to `path`, mapping failures to [`Error::Io`].
pub(crate) fn write_file(path: &Path, bytes: &[u8]) -> Result<()> {
    std::fs::write(path, bytes).map_err(|e| Error::io(path, e))
}

/// The material for a surface named `name` with colour `albedo` in a file: the acoustic data of
/// the [`MaterialKind`] of that name (also after stripping a `.001`-style suffix), else neutral
/// plaster acoustics ([`Material::from_color`]). Non-finite colours become [`DEFAULT_ALBEDO`];
/// components are clamped to [0, 1].
pub fn material_for(name: &str, albedo: [f32; 3]) -> Material {
    let albedo = if albedo.iter().all(|c| c.is_finite()) { albedo.map(|c| c.clamp(0.0, 1.0)) } else { DEFAULT_ALBEDO };
    match kind_for_name(name) {
        Some(kind) => Material { name: name.to_string(), albedo, ..kind.material() },
        None => Material::from_color(name, albedo),
    }
}

/// The [`MaterialKind`] named `name`, or named by `name` without a `.<digits>` suffix.
fn kind_for_name(name: &str) -> Option<MaterialKind> {
    MaterialKind::from_name(name).or_else(|| {
        let (base, suffix) = name.rsplit_once('.')?;
        let digits = !suffix.is_empty() && suffix.bytes().all(|b| b.is_ascii_digit());
        if digits {
            MaterialKind::from_name(base)
        } else {
            None
        }
    })
}

/// A material table filled while parsing: one entry per distinct name, in order of first use.
#[derive(Default)]
pub(crate) struct MaterialTable {
    materials: Vec<Material>,
    by_name: HashMap<String, u16>,
}

impl MaterialTable {
    /// Index of the material named `name`, adding it with colour `albedo` on first use.
    /// Fails (with a message) past 65 536 materials.
    pub(crate) fn index(&mut self, name: &str, albedo: [f32; 3]) -> std::result::Result<u16, String> {
        if let Some(&i) = self.by_name.get(name) {
            return Ok(i);
        }
        let i = u16::try_from(self.materials.len())
            .map_err(|_| format!("more than {} materials (at '{name}')", u16::MAX as usize + 1))?;
        self.materials.push(material_for(name, albedo));
        self.by_name.insert(name.to_string(), i);
        Ok(i)
    }

    /// The finished table.
    pub(crate) fn into_materials(self) -> Vec<Material> {
        self.materials
    }
}

/// Names for writing `materials` to a file: whitespace and `#` replaced by `_`, empty names filled in,
/// repeated names made unique with a `.001`-style suffix (which [`material_for`] ignores when it
/// looks up the kind).
pub(crate) fn file_material_names(materials: &[Material]) -> Vec<String> {
    let mut used = std::collections::HashSet::new();
    let mut names = Vec::with_capacity(materials.len());
    for (i, m) in materials.iter().enumerate() {
        let mut base: String =
            m.name.chars().map(|c| if c.is_whitespace() || c.is_control() || c == '#' { '_' } else { c }).collect();
        if base.is_empty() {
            base = format!("material_{i}");
        }
        let mut name = base.clone();
        let mut n = 1;
        while !used.insert(name.clone()) {
            name = format!("{base}.{n:03}");
            n += 1;
        }
        names.push(name);
    }
    names
}

/// One colour per vertex for writing: the mesh's own vertex colours, else the albedo of the first
/// triangle using each vertex ([`DEFAULT_ALBEDO`] for unused vertices).
pub(crate) fn colors_for_export(mesh: &TriangleMesh) -> Vec<[f32; 3]> {
    if let Some(colors) = &mesh.vertex_colors {
        return colors.clone();
    }
    let mut colors = vec![None; mesh.positions.len()];
    for (t, &m) in mesh.triangles.iter().zip(&mesh.triangle_materials) {
        let albedo = mesh.materials.get(m as usize).map_or(DEFAULT_ALBEDO, |m| m.albedo);
        for &v in t {
            if let Some(c @ None) = colors.get_mut(v as usize) {
                *c = Some(albedo);
            }
        }
    }
    colors.into_iter().map(|c| c.unwrap_or(DEFAULT_ALBEDO)).collect()
}

/// Appends the fan triangulation `(v0, vi, vi+1)` of a convex polygon to `triangles`, each with
/// material `material`. Polygons with fewer than three corners add nothing.
pub(crate) fn push_fan(triangles: &mut Vec<[u32; 3]>, materials: &mut Vec<u16>, polygon: &[u32], material: u16) {
    if let Some((&first, rest)) = polygon.split_first() {
        for pair in rest.windows(2) {
            triangles.push([first, pair[0], pair[1]]);
            materials.push(material);
        }
    }
}
