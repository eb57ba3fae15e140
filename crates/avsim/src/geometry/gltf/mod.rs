//! glTF 2.0 (`.gltf` JSON and `.glb` binary): the default scene's node tree with node transforms
//! (matrices or translation/rotation/scale) applied, triangle primitives (indexed or not; strips
//! and fans converted, points and lines skipped), each material's base colour factor, and
//! `COLOR_0` vertex colours when present.
//!
//! The `gltf` crate parses and validates the JSON; this module reads the GLB container, the
//! buffers (GLB `BIN` chunk, `data:` URIs, external files beside the document) and the accessors
//! itself, checking every offset against the bytes there are, so malformed files fail with a
//! message rather than a panic.

mod uri;

use super::formats::{self, MaterialTable, DEFAULT_ALBEDO, DEFAULT_MATERIAL_NAME};
use super::mesh::TriangleMesh;
use crate::error::{Error, Result};
use crate::math::Vec3;
use ::gltf::accessor::DataType;
use ::gltf::mesh::Mode;
use ::gltf::{Accessor, Document, Semantic};
use std::path::Path;
use uri::{decode_base64, percent_decode};

const FORMAT: &str = "glTF";
/// Deepest node nesting followed (deeper means a cycle or a hostile file).
const MAX_NODE_DEPTH: usize = 1024;
/// Most node visits (instances) followed.
const MAX_NODE_VISITS: usize = 1 << 20;

/// A column-major 4×4 affine transform (`m[column][row]`), as glTF stores it.
type Mat4 = [[f64; 4]; 4];

const IDENTITY: Mat4 = [[1.0, 0.0, 0.0, 0.0], [0.0, 1.0, 0.0, 0.0], [0.0, 0.0, 1.0, 0.0], [0.0, 0.0, 0.0, 1.0]];

/// Parses the glTF or GLB file `bytes` read from `path` (external buffers are read beside it).
pub fn parse_gltf(bytes: &[u8], path: &Path) -> Result<TriangleMesh> {
    let fail = |m: String| Error::format(FORMAT, path, m);
    let (json, blob) = if bytes.starts_with(b"glTF") { split_glb(bytes).map_err(fail)? } else { (bytes, None) };
    let root: ::gltf::json::Root =
        ::gltf::json::deserialize::from_slice(json).map_err(|e| fail(format!("invalid JSON: {e}")))?;
    check_position_accessors(&root).map_err(fail)?;
    // `from_json` validates every index; the unwind guard is a second line of defence against a
    // panic inside the third-party validator on a hostile file.
    let document = std::panic::catch_unwind(std::panic::AssertUnwindSafe(|| Document::from_json(root)))
        .map_err(|_| fail("invalid document (the glTF validator failed)".into()))?
        .map_err(|e| fail(format!("invalid document: {e}")))?;
    let buffers = load_buffers(&document, blob, path)?;
    let mut out = Builder::default();

    let mut stack: Vec<(::gltf::Node, Mat4, usize)> = Vec::new();
    match document.default_scene().or_else(|| document.scenes().next()) {
        Some(scene) => stack.extend(scene.nodes().map(|n| (n, IDENTITY, 0))),
        None => {
            // No scene: every mesh once, untransformed.
            for mesh in document.meshes() {
                out.add_mesh(&mesh, &IDENTITY, &buffers).map_err(fail)?;
            }
        }
    }
    let mut visits = 0;
    while let Some((node, parent, depth)) = stack.pop() {
        visits += 1;
        if depth > MAX_NODE_DEPTH || visits > MAX_NODE_VISITS {
            return Err(fail(format!(
                "node {} is nested more than {MAX_NODE_DEPTH} deep or visited more than {MAX_NODE_VISITS} times \
                 (a cycle in the node tree?)",
                node.index()
            )));
        }
        let local = node.transform().matrix().map(|c| c.map(f64::from));
        let world = multiply(&parent, &local);
        if let Some(mesh) = node.mesh() {
            out.add_mesh(&mesh, &world, &buffers).map_err(fail)?;
        }
        stack.extend(node.children().map(|c| (c, world, depth + 1)));
    }
    Ok(out.finish())
}

/// Checks that every `POSITION` attribute names an existing accessor: gltf-json 1.4 indexes
/// the accessor list with it before validating the index (and would panic).
fn check_position_accessors(root: &::gltf::json::Root) -> std::result::Result<(), String> {
    use ::gltf::json::validation::Checked;
    for (m, mesh) in root.meshes.iter().enumerate() {
        for (p, primitive) in mesh.primitives.iter().enumerate() {
            if let Some(index) = primitive.attributes.get(&Checked::Valid(::gltf::json::mesh::Semantic::Positions)) {
                if index.value() >= root.accessors.len() {
                    return Err(format!(
                        "mesh {m} primitive {p}: POSITION accessor {} does not exist ({} accessors)",
                        index.value(),
                        root.accessors.len()
                    ));
                }
            }
        }
    }
    Ok(())
}

/// Splits a GLB container into its JSON chunk and optional `BIN` chunk.
fn split_glb(bytes: &[u8]) -> std::result::Result<(&[u8], Option<Vec<u8>>), String> {
    let word = |at: usize| -> Option<u32> { bytes.get(at..at + 4)?.try_into().ok().map(u32::from_le_bytes) };
    let version = word(4).ok_or("truncated GLB header")?;
    if version != 2 {
        return Err(format!("GLB version {version}, expected 2"));
    }
    let length = word(8).ok_or("truncated GLB header")? as usize;
    if length > bytes.len() {
        return Err(format!("the GLB header says {length} bytes but the file has {} (truncated?)", bytes.len()));
    }
    let mut at = 12;
    let mut json = None;
    let mut bin = None;
    while at < length {
        let (Some(chunk_len), Some(kind)) = (word(at), word(at + 4)) else {
            return Err(format!("truncated GLB chunk header at byte {at}"));
        };
        let start = at + 8;
        let end = start.checked_add(chunk_len as usize).filter(|&e| e <= length);
        let data = end.and_then(|e| bytes.get(start..e)).ok_or_else(|| {
            format!("GLB chunk at byte {at} claims {chunk_len} bytes past the end of the file (truncated?)")
        })?;
        match kind {
            0x4E4F_534A if json.is_none() => json = Some(data),
            0x004E_4942 if bin.is_none() => bin = Some(data.to_vec()),
            _ => {} // unknown chunks are skipped, as the specification asks
        }
        at = start + chunk_len as usize;
        at += (4 - at % 4) % 4;
    }
    let json = json.ok_or("the GLB has no JSON chunk")?;
    Ok((json, bin))
}

/// The bytes of every buffer of `document`.
fn load_buffers(document: &Document, mut blob: Option<Vec<u8>>, path: &Path) -> Result<Vec<Vec<u8>>> {
    let fail = |m: String| Error::format(FORMAT, path, m);
    let mut buffers = Vec::new();
    for buffer in document.buffers() {
        let i = buffer.index();
        let data = match buffer.source() {
            ::gltf::buffer::Source::Bin => {
                blob.take().ok_or_else(|| fail(format!("buffer {i} refers to a GLB BIN chunk there is not")))?
            }
            ::gltf::buffer::Source::Uri(uri) => match uri.strip_prefix("data:") {
                Some(rest) => {
                    let encoded = rest
                        .split_once(";base64,")
                        .map(|(_, d)| d)
                        .ok_or_else(|| fail(format!("buffer {i}: only base64 data URIs are supported")))?;
                    decode_base64(encoded).map_err(|m| fail(format!("buffer {i}: {m}")))?
                }
                None => {
                    let relative = percent_decode(uri).map_err(|m| fail(format!("buffer {i}: {m}")))?;
                    let file = path.parent().unwrap_or(Path::new("")).join(relative);
                    std::fs::read(&file).map_err(|e| Error::io(&file, e))?
                }
            },
        };
        if data.len() < buffer.length() {
            return Err(fail(format!("buffer {i} has {} bytes, the document says {}", data.len(), buffer.length())));
        }
        buffers.push(data);
    }
    Ok(buffers)
}

/// `a · b` for column-major matrices.
fn multiply(a: &Mat4, b: &Mat4) -> Mat4 {
    let mut m = [[0.0; 4]; 4];
    for (c, column) in m.iter_mut().enumerate() {
        for (r, value) in column.iter_mut().enumerate() {
            *value = (0..4).map(|k| a[k][r] * b[c][k]).sum();
        }
    }
    m
}

/// `m · (p, 1)`.
fn transform_point(m: &Mat4, p: [f64; 3]) -> Vec3 {
    let row = |r: usize| m[0][r] * p[0] + m[1][r] * p[1] + m[2][r] * p[2] + m[3][r];
    Vec3::new(row(0) as f32, row(1) as f32, row(2) as f32)
}

/// Determinant of the linear part: negative when the transform mirrors (winding flips).
fn determinant3(m: &Mat4) -> f64 {
    m[0][0] * (m[1][1] * m[2][2] - m[2][1] * m[1][2]) - m[1][0] * (m[0][1] * m[2][2] - m[2][1] * m[0][2])
        + m[2][0] * (m[0][1] * m[1][2] - m[1][1] * m[0][2])
}

/// The mesh being assembled.
#[derive(Default)]
struct Builder {
    mesh: TriangleMesh,
    colors: Vec<[f32; 3]>,
    any_color: bool,
    table: MaterialTable,
}

impl Builder {
    fn add_mesh(&mut self, mesh: &::gltf::Mesh, world: &Mat4, buffers: &[Vec<u8>]) -> std::result::Result<(), String> {
        for primitive in mesh.primitives() {
            let at = format!("mesh {} primitive {}", mesh.index(), primitive.index());
            let Some(position) = primitive.get(&Semantic::Positions) else { continue };
            let mode = primitive.mode();
            if !matches!(mode, Mode::Triangles | Mode::TriangleStrip | Mode::TriangleFan) {
                continue;
            }
            let positions = read_accessor(&position, buffers, &[3]).map_err(|m| format!("{at} POSITION: {m}"))?;
            let n = positions.len() / 3;
            let indices: Vec<u32> = match primitive.indices() {
                Some(acc) => read_accessor(&acc, buffers, &[1])
                    .map_err(|m| format!("{at} indices: {m}"))?
                    .into_iter()
                    .map(|v| {
                        if v >= 0.0 && v < n as f64 {
                            Ok(v as u32)
                        } else {
                            Err(format!("{at}: index {v} out of range for {n} vertices"))
                        }
                    })
                    .collect::<std::result::Result<_, _>>()?,
                None => (0..u32::try_from(n).map_err(|_| format!("{at}: too many vertices"))?).collect(),
            };

            let material = primitive.material();
            let base = material.pbr_metallic_roughness().base_color_factor();
            let base = [base[0], base[1], base[2]];
            let name = match (material.index(), material.name()) {
                (Some(_), Some(name)) if !name.is_empty() => name.to_string(),
                (Some(i), _) => format!("material_{i}"),
                (None, _) => DEFAULT_MATERIAL_NAME.to_string(),
            };
            let albedo = if material.index().is_some() { base } else { DEFAULT_ALBEDO };
            let material_id = self.table.index(&name, albedo).map_err(|m| format!("{at}: {m}"))?;

            let vertex_colors = match primitive.get(&Semantic::Colors(0)) {
                Some(acc) => {
                    let dims = acc.dimensions().multiplicity();
                    let c = read_accessor(&acc, buffers, &[3, 4]).map_err(|m| format!("{at} COLOR_0: {m}"))?;
                    if c.len() / dims != n {
                        return Err(format!("{at}: COLOR_0 has {} entries for {n} vertices", c.len() / dims));
                    }
                    Some((c, dims))
                }
                None => None,
            };

            let offset = self.mesh.positions.len();
            if offset + n > u32::MAX as usize {
                return Err(format!("{at}: more than {} vertices in all", u32::MAX));
            }
            self.mesh.positions.extend(positions.chunks_exact(3).map(|p| transform_point(world, [p[0], p[1], p[2]])));
            match &vertex_colors {
                Some((c, dims)) => {
                    self.any_color = true;
                    self.colors.extend(c.chunks_exact(*dims).map(|c| {
                        [0, 1, 2].map(|k| formats::color_component(c.get(k).copied().unwrap_or(1.0) as f32 * base[k]))
                    }));
                }
                None => self.colors.extend(std::iter::repeat_n(albedo.map(formats::color_component), n)),
            }

            let flip = determinant3(world) < 0.0;
            let base_index = offset as u32;
            let mut push = |a: u32, b: u32, c: u32| {
                let (b, c) = if flip { (c, b) } else { (b, c) };
                self.mesh.triangles.push([a + base_index, b + base_index, c + base_index]);
                self.mesh.triangle_materials.push(material_id);
            };
            match mode {
                Mode::TriangleStrip => {
                    for (k, w) in indices.windows(3).enumerate() {
                        if k % 2 == 0 {
                            push(w[0], w[1], w[2]);
                        } else {
                            push(w[1], w[0], w[2]);
                        }
                    }
                }
                Mode::TriangleFan => {
                    if let Some((&first, rest)) = indices.split_first() {
                        for w in rest.windows(2) {
                            push(first, w[0], w[1]);
                        }
                    }
                }
                _ => {
                    for t in indices.chunks_exact(3) {
                        push(t[0], t[1], t[2]);
                    }
                }
            }
        }
        Ok(())
    }

    fn finish(mut self) -> TriangleMesh {
        self.mesh.materials = self.table.into_materials();
        self.mesh.vertex_colors = self.any_color.then_some(self.colors);
        self.mesh
    }
}

/// Reads every component of `accessor` as `f64` (integers exactly, normalised integers mapped
/// to [0, 1] or [−1, 1]), checking that it has one of `dims` components per element and that
/// all its bytes lie inside its buffer view and buffer.
fn read_accessor(accessor: &Accessor, buffers: &[Vec<u8>], dims: &[usize]) -> std::result::Result<Vec<f64>, String> {
    let i = accessor.index();
    if accessor.sparse().is_some() {
        return Err(format!("accessor {i} is sparse, which is not supported"));
    }
    let view = accessor.view().ok_or_else(|| format!("accessor {i} has no bufferView"))?;
    let components = accessor.dimensions().multiplicity();
    if !dims.contains(&components) {
        return Err(format!("accessor {i} has {components} components per element, expected {dims:?}"));
    }
    let ty = accessor.data_type();
    let size = ty.size();
    let element = size * components;
    let stride = view.stride().unwrap_or(element);
    if stride < element {
        return Err(format!("accessor {i}: byteStride {stride} is smaller than its element size {element}"));
    }
    let buffer = buffers.get(view.buffer().index()).ok_or_else(|| format!("accessor {i}: missing buffer"))?;
    let view_end = view
        .offset()
        .checked_add(view.length())
        .filter(|&e| e <= buffer.len())
        .ok_or_else(|| format!("buffer view {} ends past its buffer of {} bytes", view.index(), buffer.len()))?;
    let start = view.offset().saturating_add(accessor.offset());
    let count = accessor.count();
    if count == 0 {
        return Ok(Vec::new());
    }
    let end = (count - 1).checked_mul(stride).and_then(|s| s.checked_add(start)).and_then(|s| s.checked_add(element));
    if end.is_none_or(|e| e > view_end) {
        return Err(format!(
            "accessor {i}: {count} elements of {element} bytes (stride {stride}) from byte {start} run past its \
             buffer view, which ends at byte {view_end}"
        ));
    }
    let normalized = accessor.normalized();
    let mut out = Vec::with_capacity(count * components);
    for e in 0..count {
        let at = start + e * stride;
        for k in 0..components {
            out.push(component(buffer, at + k * size, ty, normalized));
        }
    }
    Ok(out)
}

/// One component of type `ty` at byte `at` (in range: checked by the caller; 0 otherwise).
fn component(buffer: &[u8], at: usize, ty: DataType, normalized: bool) -> f64 {
    fn bytes<const N: usize>(buffer: &[u8], at: usize) -> [u8; N] {
        buffer.get(at..at + N).and_then(|b| b.try_into().ok()).unwrap_or([0; N])
    }
    let (value, scale) = match ty {
        DataType::I8 => (f64::from(i8::from_le_bytes(bytes(buffer, at))), 127.0),
        DataType::U8 => (f64::from(u8::from_le_bytes(bytes(buffer, at))), 255.0),
        DataType::I16 => (f64::from(i16::from_le_bytes(bytes(buffer, at))), 32767.0),
        DataType::U16 => (f64::from(u16::from_le_bytes(bytes(buffer, at))), 65535.0),
        DataType::U32 => (f64::from(u32::from_le_bytes(bytes(buffer, at))), u32::MAX as f64),
        DataType::F32 => return f64::from(f32::from_le_bytes(bytes(buffer, at))),
    };
    if normalized {
        (value / scale).max(-1.0)
    } else {
        value
    }
}
