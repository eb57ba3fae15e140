//! What the mesh formats (OBJ, PLY, glTF) share: the default material, the table of materials
//! met while parsing, colour clamping, polygon fans, and the names and colours written out.
//!
//! [`super::io`] dispatches to the formats by extension; the formats take what they share from
//! here, so that none of them imports the dispatcher that calls it.

use super::material::{Material, MaterialKind};
use super::mesh::TriangleMesh;
use crate::error::{Error, Result};
use std::collections::HashMap;
use std::path::Path;

/// Albedo of surfaces whose file names no colour (linear RGB).
pub const DEFAULT_ALBEDO: [f32; 3] = [0.7, 0.7, 0.7];

/// Name of the material given to faces whose file names none.
pub const DEFAULT_MATERIAL_NAME: &str = "default";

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

/// A colour component from a file, made safe for rendering: clamped to [0, 1], non-finite → 1.
pub(crate) fn color_component(c: f32) -> f32 {
    if c.is_finite() {
        c.clamp(0.0, 1.0)
    } else {
        1.0
    }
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
