//! Stanford PLY: a reader for ASCII and binary (little/big endian) files and a binary writer.
//!
//! The reader takes any element/property layout: `vertex` gives `x y z` and optional
//! `red green blue` (integer types scaled to [0, 1], floats as they are); `face` gives
//! `vertex_indices` (or `vertex_index`) lists of any count type, n-gons fan-triangulated, and an
//! optional `material_index`; every other element and property, lists included, is skipped.
//! Counts in the header are checked against the bytes that follow before anything is allocated.
//!
//! The writer keeps material names and colours in `comment avsim_material <i> <r> <g> <b> <name>`
//! header lines plus a per-face `material_index`, which this reader turns back into materials.

mod header;
mod values;
mod write;

pub use write::write_ply;

use super::formats::{self, MaterialTable, DEFAULT_ALBEDO, DEFAULT_MATERIAL_NAME};
use super::mesh::TriangleMesh;
use crate::error::{Error, Result};
use crate::math::Vec3;
use header::{
    parse_header, Element, Encoding, Header, Property, PropertyKind, DERIVED_COLORS_COMMENT, MATERIAL_COMMENT,
};
use std::path::Path;
use values::{AsciiValues, BinaryValues, Values};

const FORMAT: &str = "PLY";

/// Parses the PLY file `bytes` read from `path`.
pub fn parse_ply(bytes: &[u8], path: &Path) -> Result<TriangleMesh> {
    let header = parse_header(bytes).map_err(|m| Error::format(FORMAT, path, format!("header: {m}")))?;
    let body = bytes.get(header.body_offset..).unwrap_or(&[]);
    let result = match header.encoding {
        Encoding::Ascii => read_body(&mut AsciiValues { data: body, pos: 0, line: 1 }, &header),
        Encoding::Binary { big_endian } => read_body(&mut BinaryValues { data: body, pos: 0, big_endian }, &header),
    };
    result.map_err(|m| Error::format(FORMAT, path, m))
}

/// What a vertex property feeds.
#[derive(Clone, Copy, PartialEq)]
enum VertexRole {
    Coord(usize),
    Color(usize, f32),
    Skip,
}

fn read_body<V: Values>(values: &mut V, header: &Header) -> std::result::Result<TriangleMesh, String> {
    let ascii = header.encoding == Encoding::Ascii;
    let mut positions: Vec<Vec3> = Vec::new();
    let mut colors: Option<Vec<[f32; 3]>> = None;
    let mut seen_vertex = false;
    let mut triangles = Vec::new();
    let mut triangle_materials = Vec::new();
    let mut table = MaterialTable::default();
    let file_materials = file_materials(&header.comments, &mut table)?;

    for element in &header.elements {
        let min_row = element.min_row_bytes(ascii);
        let remaining = values.remaining() as u64 + u64::from(ascii);
        if min_row > 0 && element.count > remaining / min_row {
            return Err(format!(
                "the header declares {} '{}' elements but only {} bytes of data follow",
                element.count,
                element.name,
                values.remaining()
            ));
        }
        // Safe to allocate now: `count` rows fit in the bytes that follow.
        let capacity = if min_row > 0 { element.count as usize } else { 0 };
        let in_element = |m: String| format!("'{}' element: {m}", element.name);
        match element.name.as_str() {
            "vertex" if !seen_vertex => {
                seen_vertex = true;
                positions.reserve_exact(capacity);
                colors = read_vertices(values, element, &mut positions, capacity).map_err(in_element)?;
            }
            "face" => {
                // A face takes 8 bytes or more (`3 0 1 2\n`, or a count and three indices), so this
                // reserves at most about twice the file size even when the header lies.
                let faces = capacity.min(values.remaining() / 8);
                triangles.reserve(faces);
                triangle_materials.reserve(faces);
                read_faces(values, element, file_materials, &mut table, &mut triangles, &mut triangle_materials)
                    .map_err(in_element)?;
            }
            _ if min_row == 0 => {} // no properties: nothing stored per row
            _ => {
                for row in 0..element.count {
                    for p in &element.properties {
                        read_property(values, p.kind, |_| {}).map_err(|m| in_element(format!("row {row}: {m}")))?;
                    }
                }
            }
        }
    }
    if !seen_vertex {
        return Err("no 'vertex' element".into());
    }
    if header.comments.iter().any(|c| c == DERIVED_COLORS_COMMENT) {
        colors = None;
    }
    Ok(TriangleMesh {
        positions,
        triangles,
        triangle_materials,
        materials: table.into_materials(),
        vertex_colors: colors,
    })
}

/// Reads one property of a row, passing each value (a list's items, not its count) to `sink`.
fn read_property<V: Values>(
    values: &mut V,
    kind: PropertyKind,
    mut sink: impl FnMut(f64),
) -> std::result::Result<(), String> {
    match kind {
        PropertyKind::Scalar(t) => sink(values.next(t)?),
        PropertyKind::List { count, item } => {
            let n = values.next(count)?;
            if n < 0.0 {
                return Err(format!("{}: negative list length {n}", values.location()));
            }
            for _ in 0..n as u64 {
                sink(values.next(item)?);
            }
        }
    }
    Ok(())
}

/// Reads the vertex rows; returns the colours when the element has any colour property.
fn read_vertices<V: Values>(
    values: &mut V,
    element: &Element,
    positions: &mut Vec<Vec3>,
    capacity: usize,
) -> std::result::Result<Option<Vec<[f32; 3]>>, String> {
    let roles: Vec<VertexRole> = element
        .properties
        .iter()
        .map(|p| {
            let scale = match p.kind {
                PropertyKind::Scalar(t) => t.color_scale(),
                PropertyKind::List { .. } => return VertexRole::Skip,
            };
            match p.name.as_str() {
                "x" => VertexRole::Coord(0),
                "y" => VertexRole::Coord(1),
                "z" => VertexRole::Coord(2),
                "red" | "r" | "diffuse_red" => VertexRole::Color(0, scale),
                "green" | "g" | "diffuse_green" => VertexRole::Color(1, scale),
                "blue" | "b" | "diffuse_blue" => VertexRole::Color(2, scale),
                _ => VertexRole::Skip,
            }
        })
        .collect();
    for (axis, name) in ["x", "y", "z"].iter().enumerate() {
        if !roles.contains(&VertexRole::Coord(axis)) {
            return Err(format!("the 'vertex' element has no scalar property '{name}'"));
        }
    }
    let has_color = roles.iter().any(|r| matches!(r, VertexRole::Color(..)));
    let mut colors = if has_color { Vec::with_capacity(capacity) } else { Vec::new() };
    for row in 0..element.count {
        let mut p = [0.0f32; 3];
        let mut c = [1.0f32; 3];
        for (prop, &role) in element.properties.iter().zip(&roles) {
            read_property(values, prop.kind, |v| match role {
                VertexRole::Coord(axis) => p[axis] = v as f32,
                VertexRole::Color(channel, scale) => c[channel] = formats::color_component(v as f32 * scale),
                VertexRole::Skip => {}
            })
            .map_err(|m| format!("row {row}: {m}"))?;
        }
        positions.push(Vec3::from_array(p));
        if has_color {
            colors.push(c);
        }
    }
    Ok(has_color.then_some(colors))
}

/// Reads the face rows, fan-triangulating each polygon.
fn read_faces<V: Values>(
    values: &mut V,
    element: &Element,
    file_materials: usize,
    table: &mut MaterialTable,
    triangles: &mut Vec<[u32; 3]>,
    triangle_materials: &mut Vec<u16>,
) -> std::result::Result<(), String> {
    let is_indices = |p: &Property| {
        matches!(p.kind, PropertyKind::List { .. }) && (p.name == "vertex_indices" || p.name == "vertex_index")
    };
    let Some(indices_at) = element.properties.iter().position(is_indices) else {
        return Err("the 'face' element has no 'vertex_indices' list".into());
    };
    let material_at =
        element.properties.iter().position(|p| p.name == "material_index" && matches!(p.kind, PropertyKind::Scalar(_)));
    let default_material =
        if material_at.is_none() { Some(table.index(DEFAULT_MATERIAL_NAME, DEFAULT_ALBEDO)?) } else { None };
    let mut polygon: Vec<u32> = Vec::new();
    let mut bad_index = None;
    for row in 0..element.count {
        polygon.clear();
        let mut material_value = 0.0;
        for (k, prop) in element.properties.iter().enumerate() {
            let read = if k == indices_at {
                read_property(values, prop.kind, |v| {
                    if v >= 0.0 && v <= u32::MAX as f64 && v.fract() == 0.0 {
                        polygon.push(v as u32);
                    } else if bad_index.is_none() {
                        bad_index = Some(v);
                    }
                })
            } else if Some(k) == material_at {
                read_property(values, prop.kind, |v| material_value = v)
            } else {
                read_property(values, prop.kind, |_| {})
            };
            read.map_err(|m| format!("row {row}: {m}"))?;
        }
        if let Some(v) = bad_index {
            return Err(format!("face {row}: vertex index {v} is not a valid index"));
        }
        let material = match default_material {
            Some(m) => m,
            None => face_material(material_value, file_materials, table).map_err(|m| format!("face {row}: {m}"))?,
        };
        formats::push_fan(triangles, triangle_materials, &polygon, material);
    }
    Ok(())
}

/// The material of a face with `material_index = value`: one of the `file_materials` named in the
/// header comments, else `material_<value>`.
fn face_material(value: f64, file_materials: usize, table: &mut MaterialTable) -> std::result::Result<u16, String> {
    if !(value >= 0.0 && value <= u16::MAX as f64 && value.fract() == 0.0) {
        return Err(format!("material_index {value} is not a valid index"));
    }
    let index = value as usize;
    if file_materials > 0 {
        if index >= file_materials {
            return Err(format!("material_index {index} but the header names {file_materials} materials"));
        }
        return Ok(index as u16);
    }
    table.index(&format!("material_{index}"), DEFAULT_ALBEDO)
}

/// Adds the materials of `avsim_material` comments to `table` (in order) and returns how many.
fn file_materials(comments: &[String], table: &mut MaterialTable) -> std::result::Result<usize, String> {
    let mut n = 0;
    for comment in comments {
        let tokens: Vec<&str> = comment.split_ascii_whitespace().collect();
        let [MATERIAL_COMMENT, index, r, g, b, name @ ..] = tokens.as_slice() else { continue };
        let rgb = [r, g, b].map(|c| c.parse::<f32>().unwrap_or(f32::NAN));
        if index.parse::<usize>() != Ok(n) || name.is_empty() {
            return Err(format!("comment '{comment}': expected material {n} as '{MATERIAL_COMMENT} {n} r g b name'"));
        }
        table.index(&name.join(" "), rgb)?;
        n += 1;
    }
    Ok(n)
}
