//! Wavefront OBJ with MTL materials: a small, strict-where-it-matters reader and a writer.
//!
//! Read: `v x y z [w]` (or `v x y z r g b` with vertex colours), `f` with `v`, `v/vt`, `v//vn`
//! or `v/vt/vn` corners and negative (relative) indices, polygons fan-triangulated, `usemtl`,
//! `mtllib` (the `Kd` of each `newmtl`; a missing MTL file gives the default grey). Texture
//! coordinates, normals, groups, lines and free-form geometry are ignored.

use super::formats::{self, MaterialTable, DEFAULT_ALBEDO, DEFAULT_MATERIAL_NAME};
use super::mesh::TriangleMesh;
use crate::error::{Error, Result};
use crate::math::Vec3;
use std::borrow::Cow;
use std::collections::HashMap;
use std::fmt::Write as _;
use std::path::Path;

const FORMAT: &str = "OBJ";

/// Parses the OBJ file `bytes` read from `path` (MTL files are looked up beside it).
pub fn parse_obj(bytes: &[u8], path: &Path) -> Result<TriangleMesh> {
    let fail = |line: usize, message: String| Error::format(FORMAT, path, format!("line {line}: {message}"));
    let mut positions: Vec<Vec3> = Vec::new();
    let mut colors: Vec<[f32; 3]> = Vec::new();
    let mut any_color = false;
    let mut triangles = Vec::new();
    let mut triangle_materials = Vec::new();
    let mut table = MaterialTable::default();
    let mut mtl_colors: HashMap<String, [f32; 3]> = HashMap::new();
    let mut current: Option<u16> = None;
    let mut polygon: Vec<u32> = Vec::new();

    let mut joined = String::new();
    for (i, raw) in bytes.split(|&b| b == b'\n').enumerate() {
        let line_no = i + 1;
        if raw.iter().any(|&b| b == 0 || (b < 0x20 && b != b'\t' && b != b'\r' && b != 0x0c)) {
            return Err(fail(line_no, "binary data: not a text OBJ file".into()));
        }
        let text = String::from_utf8_lossy(raw);
        let text = text.trim_end();
        // A trailing backslash continues the statement on the next line.
        if let Some(head) = text.strip_suffix('\\') {
            joined.push_str(head);
            joined.push(' ');
            continue;
        }
        let statement: Cow<str> = if joined.is_empty() {
            Cow::Borrowed(text)
        } else {
            joined.push_str(text);
            Cow::Owned(std::mem::take(&mut joined))
        };
        let line = statement.split('#').next().unwrap_or("").trim();
        let mut tokens = line.split_ascii_whitespace();
        let Some(keyword) = tokens.next() else { continue };
        match keyword {
            "v" => {
                // `v x y z`, `v x y z w` (a weight we ignore) or `v x y z r g b [a]` (a colour).
                let mut values = [0.0f32; 6];
                let mut count = 0;
                for t in tokens {
                    let v: f32 =
                        t.parse().map_err(|_| fail(line_no, format!("vertex coordinate '{t}' is not a number")))?;
                    if let Some(slot) = values.get_mut(count) {
                        *slot = v;
                    }
                    count += 1;
                }
                if count < 3 {
                    return Err(fail(line_no, format!("vertex has {count} coordinates, expected 3")));
                }
                let [x, y, z, r, g, b] = values;
                positions.push(Vec3::new(x, y, z));
                if count >= 6 {
                    colors.push([r, g, b].map(formats::color_component));
                    any_color = true;
                } else {
                    colors.push([1.0; 3]);
                }
            }
            "f" => {
                polygon.clear();
                let n = positions.len();
                for corner in tokens {
                    polygon.push(resolve_index(corner, n).map_err(|m| fail(line_no, m))?);
                }
                if polygon.len() < 3 {
                    return Err(fail(line_no, format!("face has {} corners, expected at least 3", polygon.len())));
                }
                let material = match current {
                    Some(m) => m,
                    None => {
                        let m = table.index(DEFAULT_MATERIAL_NAME, DEFAULT_ALBEDO).map_err(|m| fail(line_no, m))?;
                        current = Some(m);
                        m
                    }
                };
                formats::push_fan(&mut triangles, &mut triangle_materials, &polygon, material);
            }
            "usemtl" => {
                let name = rest_of_line(line, keyword);
                let name = if name.is_empty() { DEFAULT_MATERIAL_NAME } else { name };
                let albedo = mtl_colors.get(name).copied().unwrap_or(DEFAULT_ALBEDO);
                current = Some(table.index(name, albedo).map_err(|m| fail(line_no, m))?);
            }
            "mtllib" => {
                for file in tokens {
                    let mtl_path = path.parent().unwrap_or(Path::new("")).join(file);
                    // A missing or unreadable MTL leaves the default grey: many OBJ files ship without one.
                    if let Ok(mtl) = std::fs::read(&mtl_path) {
                        for (name, kd) in parse_mtl(&mtl) {
                            mtl_colors.entry(name).or_insert(kd);
                        }
                    }
                }
            }
            _ => {} // vt, vn, o, g, s, l, p and the rest: not needed for a triangle mesh
        }
    }

    Ok(TriangleMesh {
        positions,
        triangles,
        triangle_materials,
        materials: table.into_materials(),
        vertex_colors: any_color.then_some(colors),
    })
}

/// Everything after the keyword, trimmed (names may contain spaces).
fn rest_of_line<'a>(line: &'a str, keyword: &str) -> &'a str {
    line.get(keyword.len()..).unwrap_or("").trim()
}

/// The 0-based vertex of a face corner `v`, `v/vt`, `v//vn` or `v/vt/vn`, with `count` vertices
/// defined so far (negative indices count back from the last one).
fn resolve_index(corner: &str, count: usize) -> std::result::Result<u32, String> {
    let first = corner.split('/').next().unwrap_or("");
    let index: i64 = first.parse().map_err(|_| format!("face corner '{corner}' does not start with a vertex index"))?;
    let resolved = match index {
        0 => return Err(format!("face corner '{corner}': vertex index 0 is invalid (OBJ counts from 1)")),
        i if i > 0 => i - 1,
        i => count as i64 + i,
    };
    if resolved < 0 || resolved >= count as i64 {
        return Err(format!("face corner '{corner}' refers to vertex {index} but {count} vertices are defined so far"));
    }
    u32::try_from(resolved).map_err(|_| format!("vertex index {index} is too large"))
}

/// The `Kd` colour of each `newmtl` of an MTL file (materials without `Kd` get the default grey).
fn parse_mtl(bytes: &[u8]) -> Vec<(String, [f32; 3])> {
    let text = String::from_utf8_lossy(bytes);
    let mut out: Vec<(String, [f32; 3])> = Vec::new();
    for line in text.lines() {
        let line = line.split('#').next().unwrap_or("").trim();
        let mut tokens = line.split_ascii_whitespace();
        match tokens.next() {
            Some("newmtl") => out.push((rest_of_line(line, "newmtl").to_string(), DEFAULT_ALBEDO)),
            Some("Kd") => {
                let rgb: Vec<f32> = tokens.filter_map(|t| t.parse().ok()).collect();
                if let (Some(last), Some(&[r, g, b])) = (out.last_mut(), rgb.get(..3)) {
                    last.1 = [r, g, b];
                }
            }
            _ => {}
        }
    }
    out
}

/// Writes `mesh` (already validated) to `path` and its materials to `<stem>.mtl` beside it.
pub fn write_obj(mesh: &TriangleMesh, path: &Path) -> Result<()> {
    let stem = path.file_stem().map(|s| s.to_string_lossy().into_owned()).unwrap_or_else(|| "mesh".into());
    // `mtllib` takes whitespace-separated names, so the MTL's name has none.
    let mtl_stem: String = stem.chars().map(|c| if c.is_whitespace() { '_' } else { c }).collect();
    let mtl_name = format!("{mtl_stem}.mtl");
    let names = formats::file_material_names(&mesh.materials);

    let mut mtl = String::from("# avsim materials: diffuse albedo (linear RGB)\n");
    for (name, m) in names.iter().zip(&mesh.materials) {
        let [r, g, b] = m.albedo;
        let _ = writeln!(mtl, "newmtl {name}\nKd {r} {g} {b}\n");
    }

    let mut obj = String::with_capacity(32 * (mesh.positions.len() + mesh.triangles.len()) + 64);
    let _ = writeln!(obj, "# avsim mesh: metres, y up\nmtllib {mtl_name}");
    match &mesh.vertex_colors {
        Some(colors) => {
            for (p, [r, g, b]) in mesh.positions.iter().zip(colors) {
                let _ = writeln!(obj, "v {} {} {} {r} {g} {b}", p.x, p.y, p.z);
            }
        }
        None => {
            for p in &mesh.positions {
                let _ = writeln!(obj, "v {} {} {}", p.x, p.y, p.z);
            }
        }
    }
    let mut current = None;
    for (t, &m) in mesh.triangles.iter().zip(&mesh.triangle_materials) {
        if current != Some(m) {
            let name = names.get(m as usize).map_or(DEFAULT_MATERIAL_NAME, |s| s.as_str());
            let _ = writeln!(obj, "usemtl {name}");
            current = Some(m);
        }
        let _ = writeln!(obj, "f {} {} {}", t[0] + 1, t[1] + 1, t[2] + 1);
    }

    formats::write_file(&path.with_file_name(&mtl_name), mtl.as_bytes())?;
    formats::write_file(path, obj.as_bytes())
}
