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

use super::io::{self, MaterialTable, DEFAULT_ALBEDO, DEFAULT_MATERIAL_NAME};
use super::mesh::TriangleMesh;
use crate::error::{Error, Result};
use crate::math::Vec3;
use std::path::Path;

const FORMAT: &str = "PLY";
/// Header comment carrying one material: `avsim_material <index> <r> <g> <b> <name>`.
const MATERIAL_COMMENT: &str = "avsim_material";
/// Header comment saying the vertex colours were derived from the materials (drop them on load).
const DERIVED_COLORS_COMMENT: &str = "avsim_colors_from_materials";

/// A PLY scalar type.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
enum Scalar {
    I8,
    U8,
    I16,
    U16,
    I32,
    U32,
    F32,
    F64,
}

impl Scalar {
    fn parse(name: &str) -> Option<Scalar> {
        Some(match name {
            "char" | "int8" => Scalar::I8,
            "uchar" | "uint8" => Scalar::U8,
            "short" | "int16" => Scalar::I16,
            "ushort" | "uint16" => Scalar::U16,
            "int" | "int32" => Scalar::I32,
            "uint" | "uint32" => Scalar::U32,
            "float" | "float32" => Scalar::F32,
            "double" | "float64" => Scalar::F64,
            _ => return None,
        })
    }

    /// Size in bytes in a binary file.
    fn size(self) -> usize {
        match self {
            Scalar::I8 | Scalar::U8 => 1,
            Scalar::I16 | Scalar::U16 => 2,
            Scalar::I32 | Scalar::U32 | Scalar::F32 => 4,
            Scalar::F64 => 8,
        }
    }

    /// Factor that maps a colour component of this type to [0, 1].
    fn color_scale(self) -> f32 {
        match self {
            Scalar::I8 | Scalar::U8 => 1.0 / 255.0,
            Scalar::I16 | Scalar::U16 => 1.0 / 65535.0,
            Scalar::I32 | Scalar::U32 => 1.0 / u32::MAX as f32,
            Scalar::F32 | Scalar::F64 => 1.0,
        }
    }
}

#[derive(Clone, Copy, Debug)]
enum PropertyKind {
    Scalar(Scalar),
    List { count: Scalar, item: Scalar },
}

#[derive(Debug)]
struct Property {
    name: String,
    kind: PropertyKind,
}

#[derive(Debug)]
struct Element {
    name: String,
    count: u64,
    properties: Vec<Property>,
}

impl Element {
    /// The fewest bytes one row can take: binary sizes (a list's count only), or in ASCII one
    /// character plus a separator per property.
    fn min_row_bytes(&self, ascii: bool) -> u64 {
        self.properties
            .iter()
            .map(|p| match (ascii, p.kind) {
                (true, _) => 2,
                (false, PropertyKind::Scalar(t)) => t.size() as u64,
                (false, PropertyKind::List { count, .. }) => count.size() as u64,
            })
            .sum()
    }
}

#[derive(Clone, Copy, Debug, PartialEq, Eq)]
enum Encoding {
    Ascii,
    Binary { big_endian: bool },
}

struct Header {
    encoding: Encoding,
    elements: Vec<Element>,
    comments: Vec<String>,
    /// Byte offset of the first byte after `end_header`.
    body_offset: usize,
}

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

fn parse_header(bytes: &[u8]) -> std::result::Result<Header, String> {
    let mut pos = 0;
    let mut line_no = 0;
    let mut encoding = None;
    let mut elements: Vec<Element> = Vec::new();
    let mut comments = Vec::new();
    loop {
        let rest = bytes.get(pos..).unwrap_or(&[]);
        let Some(newline) = rest.iter().position(|&b| b == b'\n') else {
            return Err(if line_no == 0 && !bytes.starts_with(b"ply") {
                "the file does not start with 'ply'".into()
            } else {
                "no 'end_header' line (truncated file?)".into()
            });
        };
        let line = String::from_utf8_lossy(rest.get(..newline).unwrap_or(&[])).trim().to_string();
        pos += newline + 1;
        line_no += 1;
        if line_no == 1 {
            if line != "ply" {
                return Err("the file does not start with 'ply'".into());
            }
            continue;
        }
        let at = |m: String| format!("line {line_no}: {m}");
        let mut tokens = line.split_ascii_whitespace();
        match tokens.next() {
            None => {}
            Some("comment") | Some("obj_info") => {
                comments.push(line.split_once(' ').map(|(_, c)| c.trim()).unwrap_or("").to_string())
            }
            Some("format") => {
                encoding = Some(match tokens.next() {
                    Some("ascii") => Encoding::Ascii,
                    Some("binary_little_endian") => Encoding::Binary { big_endian: false },
                    Some("binary_big_endian") => Encoding::Binary { big_endian: true },
                    other => return Err(at(format!("unknown format '{}'", other.unwrap_or("")))),
                })
            }
            Some("element") => {
                let (Some(name), Some(count)) = (tokens.next(), tokens.next()) else {
                    return Err(at(format!("'{line}' should be 'element <name> <count>'")));
                };
                let count = count.parse().map_err(|_| at(format!("element count '{count}' is not a count")))?;
                elements.push(Element { name: name.to_string(), count, properties: Vec::new() });
            }
            Some("property") => {
                let Some(element) = elements.last_mut() else {
                    return Err(at("property before any element".into()));
                };
                let scalar = |t: Option<&str>| {
                    let t = t.unwrap_or("");
                    Scalar::parse(t).ok_or_else(|| at(format!("unknown property type '{t}'")))
                };
                let first = tokens.next();
                let kind = if first == Some("list") {
                    let count = scalar(tokens.next())?;
                    if matches!(count, Scalar::F32 | Scalar::F64) {
                        return Err(at("a list count must have an integer type".into()));
                    }
                    PropertyKind::List { count, item: scalar(tokens.next())? }
                } else {
                    PropertyKind::Scalar(scalar(first)?)
                };
                let Some(name) = tokens.next() else {
                    return Err(at(format!("property '{line}' has no name")));
                };
                element.properties.push(Property { name: name.to_string(), kind });
            }
            Some("end_header") => break,
            Some(other) => return Err(at(format!("unknown header keyword '{other}'"))),
        }
    }
    let encoding = encoding.ok_or("no 'format' line")?;
    Ok(Header { encoding, elements, comments, body_offset: pos })
}

/// A stream of scalar values of the body.
trait Values {
    /// The next value, read as `ty`.
    fn next(&mut self, ty: Scalar) -> std::result::Result<f64, String>;
    /// Bytes not read yet.
    fn remaining(&self) -> usize;
    /// Where the reader is, for messages.
    fn location(&self) -> String;
}

struct BinaryValues<'a> {
    data: &'a [u8],
    pos: usize,
    big_endian: bool,
}

impl BinaryValues<'_> {
    fn take<const N: usize>(&mut self) -> std::result::Result<[u8; N], String> {
        let bytes = self
            .data
            .get(self.pos..self.pos.saturating_add(N))
            .and_then(|b| <[u8; N]>::try_from(b).ok())
            .ok_or_else(|| format!("unexpected end of data at body byte {}", self.pos))?;
        self.pos += N;
        Ok(bytes)
    }
}

macro_rules! read_binary {
    ($self:ident, $t:ty) => {{
        let b = $self.take::<{ std::mem::size_of::<$t>() }>()?;
        (if $self.big_endian { <$t>::from_be_bytes(b) } else { <$t>::from_le_bytes(b) }) as f64
    }};
}

impl Values for BinaryValues<'_> {
    fn next(&mut self, ty: Scalar) -> std::result::Result<f64, String> {
        Ok(match ty {
            Scalar::I8 => read_binary!(self, i8),
            Scalar::U8 => read_binary!(self, u8),
            Scalar::I16 => read_binary!(self, i16),
            Scalar::U16 => read_binary!(self, u16),
            Scalar::I32 => read_binary!(self, i32),
            Scalar::U32 => read_binary!(self, u32),
            Scalar::F32 => read_binary!(self, f32),
            Scalar::F64 => read_binary!(self, f64),
        })
    }

    fn remaining(&self) -> usize {
        self.data.len().saturating_sub(self.pos)
    }

    fn location(&self) -> String {
        format!("body byte {}", self.pos)
    }
}

struct AsciiValues<'a> {
    data: &'a [u8],
    pos: usize,
    line: usize,
}

impl Values for AsciiValues<'_> {
    fn next(&mut self, ty: Scalar) -> std::result::Result<f64, String> {
        while let Some(&b) = self.data.get(self.pos) {
            if !b.is_ascii_whitespace() {
                break;
            }
            self.line += usize::from(b == b'\n');
            self.pos += 1;
        }
        let start = self.pos;
        while self.data.get(self.pos).is_some_and(|b| !b.is_ascii_whitespace()) {
            self.pos += 1;
        }
        let token = self.data.get(start..self.pos).unwrap_or(&[]);
        if token.is_empty() {
            return Err(format!("unexpected end of data after body line {}", self.line));
        }
        let text = std::str::from_utf8(token).unwrap_or("<binary>");
        let value: f64 = text.parse().map_err(|_| format!("body line {}: '{text}' is not a number", self.line))?;
        let integer = !matches!(ty, Scalar::F32 | Scalar::F64);
        if integer && value.fract() != 0.0 {
            return Err(format!("body line {}: '{text}' is not an integer", self.line));
        }
        Ok(value)
    }

    fn remaining(&self) -> usize {
        self.data.len().saturating_sub(self.pos)
    }

    fn location(&self) -> String {
        format!("body line {}", self.line)
    }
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
                triangles.reserve(capacity);
                triangle_materials.reserve(capacity);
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
                VertexRole::Color(channel, scale) => c[channel] = (v as f32 * scale).clamp(0.0, 1.0),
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
        io::push_fan(triangles, triangle_materials, &polygon, material);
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

/// Writes `mesh` (already validated) as binary little-endian PLY.
pub fn write_ply(mesh: &TriangleMesh, path: &Path) -> Result<()> {
    let names = io::file_material_names(&mesh.materials);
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
    let colors = io::colors_for_export(mesh);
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
    io::write_file(path, &out)
}
