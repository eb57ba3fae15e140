//! Mesh files: export → load round trips, hand-made OBJ/PLY/glTF/GLB files, and bad input that
//! must fail with a message naming the problem (never a panic).

use avsim::geometry::io::{load_mesh, save_mesh};
use avsim::geometry::{Material, MaterialKind, TriangleMesh, UpAxis};
use avsim::scene::Scene;
use avsim::{Error, Vec3};
use rand::{Rng, RngExt, SeedableRng};
use rand_chacha::ChaCha8Rng;
use std::path::{Path, PathBuf};

type Triangle = [[f32; 3]; 3];

/// Each triangle as its three corner positions, rotated so the smallest corner comes first
/// (winding kept), sorted: two meshes with the same triangles give the same list.
fn triangle_set(mesh: &TriangleMesh) -> Vec<Triangle> {
    let mut set: Vec<Triangle> = mesh
        .triangles
        .iter()
        .map(|t| {
            let c = t.map(|i| mesh.positions[i as usize].to_array());
            let first = (0..3).min_by(|&a, &b| c[a].partial_cmp(&c[b]).unwrap()).unwrap();
            [c[first], c[(first + 1) % 3], c[(first + 2) % 3]]
        })
        .collect();
    set.sort_by(|a, b| a.partial_cmp(b).unwrap());
    set
}

fn assert_same_triangles(a: &TriangleMesh, b: &TriangleMesh) {
    let (sa, sb) = (triangle_set(a), triangle_set(b));
    assert_eq!(sa.len(), sb.len(), "triangle counts differ");
    for (ta, tb) in sa.iter().zip(&sb) {
        for (pa, pb) in ta.iter().zip(tb) {
            for (x, y) in pa.iter().zip(pb) {
                assert!((x - y).abs() <= 1e-6, "triangle {ta:?} vs {tb:?}");
            }
        }
    }
}

/// Material name of each triangle, in the order of [`triangle_set`].
fn material_names_by_triangle(mesh: &TriangleMesh) -> Vec<(Triangle, String)> {
    let set = triangle_set(mesh);
    let mut named: Vec<(Triangle, String)> = mesh
        .triangles
        .iter()
        .zip(&mesh.triangle_materials)
        .map(|(t, &m)| {
            let c = t.map(|i| mesh.positions[i as usize].to_array());
            let key = *set.iter().find(|s| c.contains(&s[0]) && c.contains(&s[1]) && c.contains(&s[2])).unwrap();
            (key, mesh.materials[m as usize].name.clone())
        })
        .collect();
    named.sort_by(|a, b| a.partial_cmp(b).unwrap());
    named
}

/// A floor slab, a table and a wall of three materials, two of them acoustic kinds.
fn test_mesh() -> TriangleMesh {
    let mut mesh = TriangleMesh::default();
    let carpet = mesh.add_material(MaterialKind::Carpet.material());
    let wood = mesh.add_material(MaterialKind::WoodFurniture.material());
    let paint = mesh.add_material(Material::from_color("blue_paint", [0.1, 0.2, 0.9]));
    mesh.push_box(Vec3::new(0.0, -0.1, 0.0), Vec3::new(4.0, 0.0, 5.0), carpet);
    mesh.push_box(Vec3::new(1.0, 0.0, 1.0), Vec3::new(2.2, 0.75, 1.8), wood);
    mesh.push_quad(
        Vec3::new(0.0, 0.0, 0.0),
        Vec3::new(0.0, 0.0, 5.0),
        Vec3::new(0.0, 2.7, 5.0),
        Vec3::new(0.0, 2.7, 0.0),
        paint,
    );
    mesh
}

fn write(dir: &Path, name: &str, bytes: &[u8]) -> PathBuf {
    let path = dir.join(name);
    std::fs::write(&path, bytes).unwrap();
    path
}

fn error_message(path: &Path) -> String {
    match load_mesh(path, UpAxis::Y) {
        Ok(mesh) => panic!("{} loaded ({} triangles) but should fail", path.display(), mesh.num_triangles()),
        Err(e) => e.to_string(),
    }
}

fn check_round_trip(ext: &str) {
    let dir = tempfile::tempdir().unwrap();
    let original = test_mesh();
    let path = dir.path().join(format!("room.{ext}"));
    save_mesh(&original, &path).unwrap();
    let loaded = load_mesh(&path, UpAxis::Y).unwrap();
    assert_same_triangles(&original, &loaded);
    assert_eq!(material_names_by_triangle(&original), material_names_by_triangle(&loaded));
    // Acoustic kinds come back with their acoustic data and the file's colour.
    for kind in [MaterialKind::Carpet, MaterialKind::WoodFurniture] {
        let m = loaded.materials.iter().find(|m| m.name == kind.material().name).unwrap();
        assert_eq!(*m, kind.material(), "{ext}: {}", m.name);
    }
    let paint = loaded.materials.iter().find(|m| m.name == "blue_paint").unwrap();
    assert_eq!(paint.albedo, [0.1, 0.2, 0.9]);
    assert_eq!(
        loaded.vertex_colors, None,
        "{ext}: colours derived from materials must not come back as vertex colours"
    );
}

#[test]
fn obj_round_trip_keeps_triangles_and_material_names() {
    check_round_trip("obj");
}

#[test]
fn ply_round_trip_keeps_triangles_and_material_names() {
    check_round_trip("ply");
}

#[test]
fn obj_export_writes_mtl_with_kd_beside_it() {
    let dir = tempfile::tempdir().unwrap();
    save_mesh(&test_mesh(), &dir.path().join("room.obj")).unwrap();
    let mtl = std::fs::read_to_string(dir.path().join("room.mtl")).unwrap();
    assert!(mtl.contains("newmtl carpet\nKd 0.45 0.3 0.25"), "{mtl}");
    assert!(mtl.contains("newmtl blue_paint\nKd 0.1 0.2 0.9"), "{mtl}");
}

#[test]
fn vertex_colours_survive_ply_and_obj_round_trips() {
    let dir = tempfile::tempdir().unwrap();
    let mut mesh = test_mesh();
    let colors: Vec<[f32; 3]> =
        (0..mesh.positions.len()).map(|i| [i as f32 / 100.0, 0.5, 1.0 - i as f32 / 100.0]).collect();
    mesh.vertex_colors = Some(colors.clone());
    for ext in ["ply", "obj"] {
        let path = dir.path().join(format!("colored.{ext}"));
        save_mesh(&mesh, &path).unwrap();
        let loaded = load_mesh(&path, UpAxis::Y).unwrap();
        let got = loaded.vertex_colors.expect("vertex colours");
        assert_eq!(got.len(), colors.len());
        for (a, b) in got.iter().zip(&colors) {
            for k in 0..3 {
                assert!((a[k] - b[k]).abs() <= 0.5 / 255.0 + 1e-6, "{ext}: {a:?} vs {b:?}");
            }
        }
    }
}

#[test]
fn repeated_material_names_stay_distinct_and_keep_their_kind() {
    let dir = tempfile::tempdir().unwrap();
    let mut mesh = TriangleMesh::default();
    let a = mesh.add_material(MaterialKind::Carpet.material());
    let b = mesh.add_material(Material { albedo: [0.1, 0.1, 0.1], ..MaterialKind::Carpet.material() });
    mesh.push_box(Vec3::ZERO, Vec3::ONE, a);
    mesh.push_box(Vec3::splat(2.0), Vec3::splat(3.0), b);
    let path = dir.path().join("two_carpets.obj");
    save_mesh(&mesh, &path).unwrap();
    let loaded = load_mesh(&path, UpAxis::Y).unwrap();
    let names: Vec<&str> = loaded.materials.iter().map(|m| m.name.as_str()).collect();
    assert_eq!(names, ["carpet", "carpet.001"]);
    assert_eq!(loaded.materials[1].absorption, MaterialKind::Carpet.material().absorption);
    assert_eq!(loaded.materials[1].albedo, [0.1, 0.1, 0.1]);
}

#[test]
fn ascii_ply_with_quads_extra_properties_and_elements() {
    let dir = tempfile::tempdir().unwrap();
    let ply = "ply\r\nformat ascii 1.0\r\ncomment a unit cube of quads and one pentagon\r\n\
        element vertex 9\r\nproperty float x\r\nproperty float y\r\nproperty float z\r\n\
        property list uchar float extra\r\nproperty uchar red\r\nproperty uchar green\r\nproperty uchar blue\r\n\
        element face 7\r\nproperty list uchar int vertex_indices\r\nproperty list uchar float texcoord\r\n\
        element edge 1\r\nproperty int vertex1\r\nproperty int vertex2\r\nend_header\r\n\
        0 0 0 0 255 0 0\n1 0 0 1 9 255 0 0\n1 1 0 2 9 9 255 0 0\n0 1 0 0 255 0 0\n\
        0 0 1 0 0 255 0\n1 0 1 0 0 255 0\n1 1 1 0 0 255 0\n0 1 1 0 0 0 255\n0.5 2 0.5 0 0 0 255\n\
        4 0 3 2 1 0\n4 4 5 6 7 0\n4 0 1 5 4 0\n4 2 3 7 6 0\n4 1 2 6 5 0\n4 3 0 4 7 2 0.5 0.5\n\
        5 3 2 8 7 6 0\n\
        0 1\n";
    let mesh = load_mesh(&write(dir.path(), "cube.ply", ply.as_bytes()), UpAxis::Y).unwrap();
    assert_eq!(mesh.num_triangles(), 6 * 2 + 3);
    assert_eq!(mesh.positions.len(), 9);
    assert_eq!(mesh.positions[8], Vec3::new(0.5, 2.0, 0.5));
    let colors = mesh.vertex_colors.unwrap();
    assert_eq!(colors[0], [1.0, 0.0, 0.0]);
    assert_eq!(colors[7], [0.0, 0.0, 1.0]);
    // Fan triangulation of the first quad (0 3 2 1).
    assert_eq!(mesh.triangles[0], [0, 3, 2]);
    assert_eq!(mesh.triangles[1], [0, 2, 1]);
    assert_eq!(mesh.materials.len(), 1);
}

/// A binary PLY with double coordinates, float colours, an `int` face count type, a `uint`
/// index list named `vertex_index`, and an unknown element with a list after the faces.
fn binary_ply(big_endian: bool) -> Vec<u8> {
    let format = if big_endian { "binary_big_endian" } else { "binary_little_endian" };
    let header = format!(
        "ply\nformat {format} 1.0\nelement vertex 4\nproperty double x\nproperty double y\nproperty double z\n\
         property short weight\nproperty float red\nproperty float green\nproperty float blue\n\
         element face 1\nproperty int flags\nproperty list int uint vertex_index\n\
         element annotation 2\nproperty list ushort char label\nproperty uint8 id\nend_header\n"
    );
    let mut out = header.into_bytes();
    macro_rules! put {
        ($v:expr) => {
            if big_endian {
                out.extend_from_slice(&$v.to_be_bytes())
            } else {
                out.extend_from_slice(&$v.to_le_bytes())
            }
        };
    }
    let vertices = [[0.0f64, 0.0, 0.0], [2.0, 0.0, 0.0], [2.0, 0.0, -3.0], [0.0, 0.0, -3.0]];
    for (i, v) in vertices.iter().enumerate() {
        for c in v {
            put!(*c);
        }
        put!(-7i16);
        for c in [0.25f32, 0.5, i as f32 / 4.0] {
            put!(c);
        }
    }
    put!(99i32);
    put!(4i32);
    for i in [0u32, 1, 2, 3] {
        put!(i);
    }
    for (label, id) in [("door", 1u8), ("x", 2u8)] {
        put!(label.len() as u16);
        out.extend_from_slice(label.as_bytes());
        out.push(id);
    }
    out
}

#[test]
fn binary_ply_little_and_big_endian() {
    let dir = tempfile::tempdir().unwrap();
    for big in [false, true] {
        let path = write(dir.path(), &format!("quad_{big}.ply"), &binary_ply(big));
        let mesh = load_mesh(&path, UpAxis::Y).unwrap();
        assert_eq!(mesh.positions[2], Vec3::new(2.0, 0.0, -3.0), "big endian: {big}");
        assert_eq!(mesh.triangles, vec![[0, 1, 2], [0, 2, 3]]);
        assert_eq!(mesh.vertex_colors.unwrap()[3], [0.25, 0.5, 0.75]);
    }
}

#[test]
fn obj_with_negative_indices_polygons_and_corner_forms() {
    let dir = tempfile::tempdir().unwrap();
    let obj = "# test\nmtllib missing.mtl\no thing\nv 0 0 0\nv 1 0 0\nv 1 1 0\nv 0 1 0\nv -1 0.5 0\n\
        vt 0 0\nvn 0 0 1\ng walls\nusemtl tile\nf -5 -4 -3 -2 -1\nusemtl glass.002\nf 1/1 2/1/1 3//1\n\
        s off\nf 1 3 4 \\\n";
    let mesh = load_mesh(&write(dir.path(), "poly.obj", obj.as_bytes()), UpAxis::Y).unwrap();
    assert_eq!(mesh.triangles, vec![[0, 1, 2], [0, 2, 3], [0, 3, 4], [0, 1, 2], [0, 2, 3]]);
    assert_eq!(mesh.triangle_materials, vec![0, 0, 0, 1, 1]);
    // A missing MTL is not an error: grey materials with the kind's acoustics where the name says.
    assert_eq!(mesh.materials[0].name, "tile");
    assert_eq!(mesh.materials[0].albedo, [0.7, 0.7, 0.7]);
    assert_eq!(mesh.materials[0].absorption, MaterialKind::Tile.material().absorption);
    assert_eq!(mesh.materials[1].absorption, MaterialKind::Glass.material().absorption);
}

#[test]
fn obj_reads_kd_from_mtl() {
    let dir = tempfile::tempdir().unwrap();
    write(dir.path(), "m.mtl", b"newmtl red wall\nKa 0 0 0\nKd 0.9 0.1 0.1\nnewmtl brick\nKd 0.2 0.3 0.4\n");
    let obj = "mtllib m.mtl\nv 0 0 0\nv 1 0 0\nv 0 1 0\nusemtl red wall\nf 1 2 3\nusemtl brick\nf 3 2 1\n";
    let mesh = load_mesh(&write(dir.path(), "m.obj", obj.as_bytes()), UpAxis::Y).unwrap();
    assert_eq!(mesh.materials[0].name, "red wall");
    assert_eq!(mesh.materials[0].albedo, [0.9, 0.1, 0.1]);
    assert_eq!(mesh.materials[1], Material { albedo: [0.2, 0.3, 0.4], ..MaterialKind::Brick.material() });
}

#[test]
fn z_up_box_becomes_y_up() {
    let dir = tempfile::tempdir().unwrap();
    let mut z_up = TriangleMesh::default();
    let m = z_up.add_material(MaterialKind::Concrete.material());
    z_up.push_box(Vec3::new(0.0, 0.0, 0.0), Vec3::new(4.0, 5.0, 3.0), m); // 3 m tall along z
    let path = dir.path().join("zup.ply");
    save_mesh(&z_up, &path).unwrap();
    let scene = Scene::from_file(&path, UpAxis::Z).unwrap();
    assert_eq!(scene.bounds.min, Vec3::new(0.0, 0.0, -5.0));
    assert_eq!(scene.bounds.max, Vec3::new(4.0, 3.0, 0.0));
    let as_is = Scene::from_file(&path, "y".parse().unwrap()).unwrap();
    assert_eq!(as_is.bounds.max, Vec3::new(4.0, 5.0, 3.0));
    assert_eq!(scene.name(), "zup");
}

#[test]
fn unknown_up_axis_names_it() {
    let err = "x".parse::<UpAxis>().unwrap_err().to_string();
    assert!(err.contains("up_axis") && err.contains("'x'"), "{err}");
}

fn base64(bytes: &[u8]) -> String {
    const ALPHABET: &[u8] = b"ABCDEFGHIJKLMNOPQRSTUVWXYZabcdefghijklmnopqrstuvwxyz0123456789+/";
    let mut out = String::new();
    for chunk in bytes.chunks(3) {
        let b = [chunk[0], *chunk.get(1).unwrap_or(&0), *chunk.get(2).unwrap_or(&0)];
        let n = (u32::from(b[0]) << 16) | (u32::from(b[1]) << 8) | u32::from(b[2]);
        for k in 0..4 {
            if k <= chunk.len() {
                out.push(ALPHABET[((n >> (18 - 6 * k)) & 63) as usize] as char);
            } else {
                out.push('=');
            }
        }
    }
    out
}

/// A right triangle (3 float positions, u16 indices padded to 4 bytes) as glTF buffer bytes.
fn gltf_buffer() -> Vec<u8> {
    let mut buf = Vec::new();
    for p in [[0.0f32, 0.0, 0.0], [1.0, 0.0, 0.0], [0.0, 1.0, 0.0]] {
        for c in p {
            buf.extend_from_slice(&c.to_le_bytes());
        }
    }
    for i in [0u16, 1, 2, 0] {
        buf.extend_from_slice(&i.to_le_bytes());
    }
    buf
}

/// Node 0 translates by (1, 2, 3) and has child node 1, which scales by 2 and holds the mesh;
/// node 2 (a root too) mirrors x with a matrix and holds the same mesh.
fn gltf_json(buffer_uri: Option<&str>, count: usize) -> String {
    let uri = buffer_uri.map(|u| format!(r#""uri": "{u}", "#)).unwrap_or_default();
    format!(
        r#"{{
  "asset": {{"version": "2.0"}},
  "scene": 0,
  "scenes": [{{"nodes": [0, 2]}}],
  "nodes": [
    {{"translation": [1, 2, 3], "children": [1]}},
    {{"scale": [2, 2, 2], "mesh": 0}},
    {{"matrix": [-1,0,0,0, 0,1,0,0, 0,0,1,0, 0,0,-10,1], "mesh": 0}}
  ],
  "meshes": [{{"primitives": [{{"attributes": {{"POSITION": 0}}, "indices": 1, "material": 0}}]}}],
  "materials": [{{"name": "wood_floor", "pbrMetallicRoughness": {{"baseColorFactor": [0.5, 0.25, 0.125, 1]}}}}],
  "buffers": [{{{uri}"byteLength": 44}}],
  "bufferViews": [
    {{"buffer": 0, "byteOffset": 0, "byteLength": 36}},
    {{"buffer": 0, "byteOffset": 36, "byteLength": 6}}
  ],
  "accessors": [
    {{"bufferView": 0, "componentType": 5126, "count": {count}, "type": "VEC3",
      "min": [0, 0, 0], "max": [1, 1, 0]}},
    {{"bufferView": 1, "componentType": 5123, "count": 3, "type": "SCALAR"}}
  ]
}}"#
    )
}

fn glb(json: &str, bin: &[u8]) -> Vec<u8> {
    let mut json = json.as_bytes().to_vec();
    while json.len() % 4 != 0 {
        json.push(b' ');
    }
    let total = 12 + 8 + json.len() + 8 + bin.len();
    let mut out = Vec::new();
    out.extend_from_slice(b"glTF");
    out.extend_from_slice(&2u32.to_le_bytes());
    out.extend_from_slice(&(total as u32).to_le_bytes());
    out.extend_from_slice(&(json.len() as u32).to_le_bytes());
    out.extend_from_slice(b"JSON");
    out.extend_from_slice(&json);
    out.extend_from_slice(&(bin.len() as u32).to_le_bytes());
    out.extend_from_slice(b"BIN\0");
    out.extend_from_slice(bin);
    out
}

fn check_gltf_transforms(mesh: &TriangleMesh) {
    assert_eq!(mesh.num_triangles(), 2);
    // Translation (1, 2, 3) after scale 2.
    let first: Vec<Vec3> = mesh.triangles[0].iter().map(|&i| mesh.positions[i as usize]).collect();
    let second: Vec<Vec3> = mesh.triangles[1].iter().map(|&i| mesh.positions[i as usize]).collect();
    let (scaled, mirrored) = if first[0].z > 0.0 { (first, second) } else { (second, first) };
    assert_eq!(scaled, vec![Vec3::new(1.0, 2.0, 3.0), Vec3::new(3.0, 2.0, 3.0), Vec3::new(1.0, 4.0, 3.0)]);
    // The mirror flips x, so the winding is reversed to keep the front face.
    assert_eq!(mirrored, vec![Vec3::new(0.0, 0.0, -10.0), Vec3::new(0.0, 1.0, -10.0), Vec3::new(-1.0, 0.0, -10.0)]);
    assert_eq!(mesh.materials.len(), 1);
    assert_eq!(mesh.materials[0], Material { albedo: [0.5, 0.25, 0.125], ..MaterialKind::WoodFloor.material() });
}

#[test]
fn gltf_with_data_uri_applies_nested_node_transforms() {
    let dir = tempfile::tempdir().unwrap();
    let uri = format!("data:application/octet-stream;base64,{}", base64(&gltf_buffer()));
    let path = write(dir.path(), "tri.gltf", gltf_json(Some(&uri), 3).as_bytes());
    check_gltf_transforms(&load_mesh(&path, UpAxis::Y).unwrap());
}

#[test]
fn gltf_with_external_bin_beside_it() {
    let dir = tempfile::tempdir().unwrap();
    write(dir.path(), "tri data.bin", &gltf_buffer());
    let path = write(dir.path(), "tri.gltf", gltf_json(Some("tri%20data.bin"), 3).as_bytes());
    check_gltf_transforms(&load_mesh(&path, UpAxis::Y).unwrap());
    // The same document without the .bin: an I/O error naming the missing buffer file.
    std::fs::remove_file(dir.path().join("tri data.bin")).unwrap();
    let err = load_mesh(&path, UpAxis::Y).unwrap_err();
    assert!(matches!(err, Error::Io { .. }) && err.to_string().contains("tri data.bin"), "{err}");
}

#[test]
fn glb_with_bin_chunk() {
    let dir = tempfile::tempdir().unwrap();
    let path = write(dir.path(), "tri.glb", &glb(&gltf_json(None, 3), &gltf_buffer()));
    check_gltf_transforms(&load_mesh(&path, UpAxis::Y).unwrap());
}

// ---------------------------------------------------------------------------------------------
// Bad input: every case fails with an error whose message says what is wrong.

fn assert_error(path: &Path, expected: &[&str]) {
    let message = error_message(path);
    for e in expected {
        assert!(message.contains(e), "message for {} lacks '{e}': {message}", path.display());
    }
}

#[test]
fn missing_file_is_an_io_error_naming_the_path() {
    let dir = tempfile::tempdir().unwrap();
    for ext in ["obj", "ply", "gltf", "glb"] {
        let path = dir.path().join(format!("nowhere.{ext}"));
        let err = load_mesh(&path, UpAxis::Y).unwrap_err();
        assert!(matches!(err, Error::Io { .. }), "{err}");
        assert!(err.to_string().contains(&*path.to_string_lossy()), "{err}");
        let err = Scene::from_file(&path, UpAxis::Y).err().unwrap();
        assert!(matches!(err, Error::Io { .. }), "{err}");
    }
}

#[test]
fn unknown_extension_is_named() {
    let dir = tempfile::tempdir().unwrap();
    let path = write(dir.path(), "mesh.stl", b"solid x\nendsolid x\n");
    let err = load_mesh(&path, UpAxis::Y).unwrap_err();
    assert!(matches!(err, Error::InvalidArgument { .. }) && err.to_string().contains(".stl"), "{err}");
    let err = save_mesh(&test_mesh(), &dir.path().join("out.glb")).unwrap_err();
    assert!(err.to_string().contains(".glb"), "{err}");
    let err = load_mesh(&dir.path().join("noext"), UpAxis::Y).unwrap_err();
    assert!(err.to_string().contains("no extension"), "{err}");
}

#[test]
fn empty_files_fail_with_a_message() {
    let dir = tempfile::tempdir().unwrap();
    assert_error(&write(dir.path(), "e.obj", b""), &["no triangles", "e.obj"]);
    assert_error(&write(dir.path(), "e.ply", b""), &["PLY", "'ply'"]);
    assert_error(&write(dir.path(), "e.gltf", b""), &["glTF", "JSON"]);
    assert_error(&write(dir.path(), "e.glb", b""), &["glTF", "JSON"]);
}

#[test]
fn truncated_files_fail_with_a_message() {
    let dir = tempfile::tempdir().unwrap();
    let mut ply = Vec::new();
    let full = dir.path().join("full.ply");
    save_mesh(&test_mesh(), &full).unwrap();
    ply.extend(std::fs::read(&full).unwrap());
    let header_end = ply.windows(11).position(|w| w == b"end_header\n").unwrap() + 11;
    // Cut inside the face data: the vertex count still fits, the faces run out.
    let cut = write(dir.path(), "cut.ply", &ply[..ply.len() - 10]);
    assert_error(&cut, &["PLY", "'face'"]);
    // Cut inside the header.
    assert_error(&write(dir.path(), "cut_header.ply", &ply[..header_end - 5]), &["end_header"]);
    // ASCII ending early.
    let ascii = "ply\nformat ascii 1.0\nelement vertex 3\nproperty float x\nproperty float y\nproperty float z\n\
        element face 1\nproperty list uchar int vertex_indices\nend_header\n0 0 0\n1 0 0\n0 1 0\n3 0 1";
    assert_error(&write(dir.path(), "cut_ascii.ply", ascii.as_bytes()), &["unexpected end"]);

    let glb_bytes = glb(&gltf_json(None, 3), &gltf_buffer());
    assert_error(&write(dir.path(), "cut.glb", &glb_bytes[..glb_bytes.len() - 20]), &["truncated"]);
    assert_error(&write(dir.path(), "cut_header.glb", &glb_bytes[..10]), &["truncated GLB header"]);
    let json = gltf_json(Some("data:application/octet-stream;base64,AAAA"), 3);
    assert_error(&write(dir.path(), "short.gltf", json.as_bytes()), &["buffer 0 has 3 bytes"]);
    assert_error(&write(dir.path(), "cut.gltf", &json.as_bytes()[..json.len() / 2]), &["invalid JSON"]);
}

#[test]
fn header_lies_are_caught_before_allocating() {
    let dir = tempfile::tempdir().unwrap();
    let ply = "ply\nformat binary_little_endian 1.0\nelement vertex 1000000000000\nproperty float x\n\
        property float y\nproperty float z\nend_header\n\0\0\0\0";
    assert_error(&write(dir.path(), "huge.ply", ply.as_bytes()), &["1000000000000", "'vertex'"]);
    let ply = "ply\nformat ascii 1.0\nelement vertex 3\nproperty float x\nproperty float y\nproperty float z\n\
        element face 999999999999\nproperty list uchar int vertex_indices\nend_header\n0 0 0\n1 0 0\n0 1 0\n3 0 1 2\n";
    assert_error(&write(dir.path(), "huge_faces.ply", ply.as_bytes()), &["999999999999", "'face'"]);
    // A face list claiming 4 billion corners.
    let mut ply = b"ply\nformat binary_little_endian 1.0\nelement vertex 0\nproperty float x\nproperty float y\n\
        property float z\nelement face 1\nproperty list uint uint vertex_indices\nend_header\n"
        .to_vec();
    ply.extend_from_slice(&u32::MAX.to_le_bytes());
    ply.extend_from_slice(&[1, 0, 0, 0]);
    assert_error(&write(dir.path(), "huge_list.ply", &ply), &["unexpected end"]);
    // glTF accessor count larger than its buffer view.
    let uri = format!("data:application/octet-stream;base64,{}", base64(&gltf_buffer()));
    let json = gltf_json(Some(&uri), 1 << 40);
    assert_error(&write(dir.path(), "huge.gltf", json.as_bytes()), &["accessor 0", "past its buffer view"]);
    // GLB header claiming more bytes than the file has.
    let mut bytes = glb(&gltf_json(None, 3), &gltf_buffer());
    bytes[8..12].copy_from_slice(&u32::MAX.to_le_bytes());
    assert_error(&write(dir.path(), "lie.glb", &bytes), &["truncated"]);
}

#[test]
fn indices_out_of_range_are_named() {
    let dir = tempfile::tempdir().unwrap();
    let obj = "v 0 0 0\nv 1 0 0\nv 0 1 0\nf 1 2 9\n";
    assert_error(&write(dir.path(), "bad.obj", obj.as_bytes()), &["line 4", "vertex 9", "3 vertices"]);
    let obj = "v 0 0 0\nv 1 0 0\nv 0 1 0\nf -1 -2 -4\n";
    assert_error(&write(dir.path(), "bad_neg.obj", obj.as_bytes()), &["line 4", "-4"]);
    let obj = "v 0 0 0\nv 1 0 0\nv 0 1 0\nf 0 1 2\n";
    assert_error(&write(dir.path(), "zero.obj", obj.as_bytes()), &["index 0"]);
    let ply = "ply\nformat ascii 1.0\nelement vertex 3\nproperty float x\nproperty float y\nproperty float z\n\
        element face 2\nproperty list uchar int vertex_indices\nend_header\n0 0 0\n1 0 0\n0 1 0\n3 0 1 2\n3 0 1 99\n";
    assert_error(&write(dir.path(), "bad.ply", ply.as_bytes()), &["triangle 1", "99"]);
    let ply = ply.replace("3 0 1 99", "3 0 -1 2");
    assert_error(&write(dir.path(), "neg.ply", ply.as_bytes()), &["face 1", "-1"]);
    let mut buffer = gltf_buffer();
    buffer[36..38].copy_from_slice(&7u16.to_le_bytes());
    let uri = format!("data:application/octet-stream;base64,{}", base64(&buffer));
    let path = write(dir.path(), "bad.gltf", gltf_json(Some(&uri), 3).as_bytes());
    assert_error(&path, &["index 7", "3 vertices"]);
}

#[test]
fn nan_vertices_are_named() {
    let dir = tempfile::tempdir().unwrap();
    let obj = "v 0 0 0\nv nan 0 0\nv 0 1 0\nf 1 2 3\n";
    assert_error(&write(dir.path(), "nan.obj", obj.as_bytes()), &["vertex 1", "not finite"]);
    let ply = "ply\nformat ascii 1.0\nelement vertex 3\nproperty float x\nproperty float y\nproperty float z\n\
        element face 1\nproperty list uchar int vertex_indices\nend_header\n0 0 0\n1 inf 0\n0 1 0\n3 0 1 2\n";
    assert_error(&write(dir.path(), "inf.ply", ply.as_bytes()), &["vertex 1", "not finite"]);
    let mut buffer = gltf_buffer();
    buffer[12..16].copy_from_slice(&f32::NAN.to_le_bytes());
    let uri = format!("data:application/octet-stream;base64,{}", base64(&buffer));
    let path = write(dir.path(), "nan.gltf", gltf_json(Some(&uri), 3).as_bytes());
    assert_error(&path, &["not finite"]);
}

#[test]
fn malformed_content_is_named() {
    let dir = tempfile::tempdir().unwrap();
    assert_error(&write(dir.path(), "word.obj", b"v 0 zero 0\n"), &["line 1", "'zero'"]);
    assert_error(&write(dir.path(), "short.obj", b"v 0 0\n"), &["2 coordinates"]);
    assert_error(&write(dir.path(), "two.obj", b"v 0 0 0\nv 1 0 0\nf 1 2\n"), &["2 corners"]);
    assert_error(&write(dir.path(), "bin.obj", b"v 0 0 0\n\x00\x01\x02garbage\n"), &["line 2", "binary"]);
    let ply = "ply\nformat ascii 1.0\nelement vertex 1\nproperty float x\nproperty float y\nend_header\n0 0\n";
    assert_error(&write(dir.path(), "noz.ply", ply.as_bytes()), &["'z'"]);
    let ply = "ply\nformat ascii 1.0\nelement vertex 1\nproperty quad x\nend_header\n";
    assert_error(&write(dir.path(), "type.ply", ply.as_bytes()), &["line 4", "'quad'"]);
    let ply = "ply\nformat ascii 1.0\nelement vertex 1\nproperty float x\nproperty float y\nproperty float z\n\
        end_header\n0 zero 0\n";
    assert_error(&write(dir.path(), "word.ply", ply.as_bytes()), &["'zero'"]);
    let ply = "ply\nformat ascii 1.0\nproperty float x\nend_header\n";
    assert_error(&write(dir.path(), "orphan.ply", ply.as_bytes()), &["before any element"]);
    assert_error(&write(dir.path(), "nothing.ply", b"ply\nformat ascii 1.0\nend_header\n"), &["no 'vertex'"]);
    let json = r#"{"asset": {"version": "2.0"}, "nodes": [{"mesh": 5}]}"#;
    assert_error(&write(dir.path(), "dangling.gltf", json.as_bytes()), &["invalid document"]);
    let json = r#"{"asset": {"version": "2.0"}, "scene": 0, "scenes": [{"nodes": [0]}],
        "nodes": [{"children": [0]}]}"#;
    assert!(load_mesh(&write(dir.path(), "cycle.gltf", json.as_bytes()), UpAxis::Y).is_err());
}

/// Random bytes and random corruptions of valid files: any result but a panic is fine, and most
/// must be rejected.
#[test]
fn garbage_and_corrupted_files_never_panic() {
    let dir = tempfile::tempdir().unwrap();
    let mut rng = ChaCha8Rng::seed_from_u64(7);
    let mut valid: Vec<(&str, Vec<u8>)> = Vec::new();
    for ext in ["obj", "ply"] {
        let path = dir.path().join(format!("valid.{ext}"));
        save_mesh(&test_mesh(), &path).unwrap();
        valid.push((ext, std::fs::read(&path).unwrap()));
    }
    valid.push(("ply", binary_ply(true)));
    valid.push(("glb", glb(&gltf_json(None, 3), &gltf_buffer())));
    let uri = format!("data:application/octet-stream;base64,{}", base64(&gltf_buffer()));
    valid.push(("gltf", gltf_json(Some(&uri), 3).into_bytes()));
    let mut failures = 0;
    for round in 0..400 {
        let (ext, mut bytes) = if round % 5 == 0 {
            let n = rng.random_range(0..2000);
            let mut b = vec![0u8; n];
            rng.fill_bytes(&mut b);
            let ext = ["obj", "ply", "gltf", "glb"][round / 5 % 4];
            if ext == "ply" && round % 2 == 0 {
                b.splice(0..0, b"ply\nformat binary_big_endian 1.0\n".iter().copied());
            }
            (ext, b)
        } else {
            let (ext, b) = &valid[round % valid.len()];
            (*ext, b.clone())
        };
        for _ in 0..rng.random_range(1..8) {
            if bytes.is_empty() {
                break;
            }
            let at = rng.random_range(0..bytes.len());
            match rng.random_range(0..3) {
                0 => bytes[at] = rng.random(),
                1 => bytes.truncate(at),
                _ => bytes[at] = b"0123456789-.e \n/"[rng.random_range(0..16)],
            }
        }
        let path = write(dir.path(), &format!("fuzz{round}.{ext}"), &bytes);
        // Through `Scene::from_file`, so whatever loads also goes through the ray structure.
        if Scene::from_file(&path, UpAxis::Y).is_err() {
            failures += 1;
        }
    }
    assert!(failures > 100, "only {failures} of 400 corrupted files were rejected");
}
