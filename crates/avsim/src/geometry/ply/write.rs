//! The binary little-endian PLY writer.

use super::super::formats;
use super::super::mesh::TriangleMesh;
use super::header::{DERIVED_COLORS_COMMENT, MATERIAL_COMMENT};
use crate::error::Result;
use std::path::Path;

/// Writes `mesh` (already validated) as binary little-endian PLY.
pub fn write_ply(mesh: &TriangleMesh, path: &Path) -> Result<()> {
    let names = formats::file_material_names(&mesh.materials);
    let mut header = String::from("ply\nformat binary_little_endian 1.0\ncomment avsim mesh: metres, y up\n");
    for (i, (name, m)) in names.iter().zip(&mesh.materials).enumerate() {
        let [r, g, b] = m.albedo;
        header.push_str(&format!("comment {MATERIAL_COMMENT} {i} {r} {g} {b} {name}\n"));
    }
    if mesh.vertex_colors.is_none() {
        header.push_str(&format!("comment {DERIVED_COLORS_COMMENT}\n"));
    }
    header.push_str(&format!(
        "element vertex {}\nproperty float x\nproperty float y\nproperty float z\n\
         property uchar red\nproperty uchar green\nproperty uchar blue\n\
         element face {}\nproperty list uchar uint vertex_indices\nproperty ushort material_index\nend_header\n",
        mesh.positions.len(),
        mesh.triangles.len()
    ));
    let colors = formats::colors_for_export(mesh);
    let mut out = Vec::with_capacity(header.len() + 15 * mesh.positions.len() + 15 * mesh.triangles.len());
    out.extend_from_slice(header.as_bytes());
    for (p, c) in mesh.positions.iter().zip(&colors) {
        for v in [p.x, p.y, p.z] {
            out.extend_from_slice(&v.to_le_bytes());
        }
        out.extend(c.map(|v| (v.clamp(0.0, 1.0) * 255.0).round() as u8));
    }
    for (t, &m) in mesh.triangles.iter().zip(&mesh.triangle_materials) {
        out.push(3);
        for v in t {
            out.extend_from_slice(&v.to_le_bytes());
        }
        out.extend_from_slice(&m.to_le_bytes());
    }
    formats::write_file(path, &out)
}
