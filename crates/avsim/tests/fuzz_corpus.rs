//! Replays the fuzz targets' inputs on stable Rust, as part of `cargo test`: the seed corpus
//! (`fuzz/seeds/<target>/`, valid files of every variant, made by `fuzz/make_seeds.py`) and every
//! input a fuzzer once crashed on (`fuzz/regressions/<target>/`, kept after the fix). A crash
//! found by `cargo fuzz` is fixed in the code and its input added there. See docs/RELIABILITY.md.

use avsim::testing::fuzz::TARGETS;
use std::path::{Path, PathBuf};

fn inputs(kind: &str, target: &str) -> Vec<PathBuf> {
    let folder = Path::new(env!("CARGO_MANIFEST_DIR")).join("fuzz").join(kind).join(target);
    let Ok(entries) = std::fs::read_dir(&folder) else { return Vec::new() };
    let mut files: Vec<PathBuf> = entries.filter_map(|e| Some(e.ok()?.path())).filter(|p| p.is_file()).collect();
    files.sort();
    files
}

#[test]
fn every_seed_and_regression_input_runs_through_its_target() {
    let mut replayed = 0;
    for (target, run) in TARGETS {
        let seeds = inputs("seeds", target);
        assert!(!seeds.is_empty(), "target {target} has no seed inputs");
        for path in seeds.iter().chain(&inputs("regressions", target)) {
            let data = std::fs::read(path).expect("a committed input is readable");
            let outcome = std::panic::catch_unwind(|| run(&data));
            assert!(outcome.is_ok(), "{target} panicked on {}", path.display());
            replayed += 1;
        }
    }
    assert!(replayed >= TARGETS.len());
}

/// A seed mesh and what it parses to: (target, file, vertices, triangles, bounds min, bounds max,
/// has vertex colours).
type Seed = (&'static str, &'static str, usize, usize, [f32; 3], [f32; 3], bool);

#[test]
fn the_seed_meshes_parse_to_what_make_seeds_wrote() {
    // The seeds must be valid files, or the fuzzers start from nothing: each parses, to the
    // vertex and triangle counts and bounds of the mesh `fuzz/make_seeds.py` wrote.
    use avsim::geometry::{gltf::parse_gltf, obj::parse_obj, ply::parse_ply, TriangleMesh};
    type Parse = fn(&[u8], &Path) -> avsim::Result<TriangleMesh>;
    let expected: [Seed; 10] = [
        ("mesh_obj", "features.obj", 4, 4, [0.0; 3], [1.0, 1.0, 0.0], true),
        ("mesh_obj", "quad.obj", 4, 2, [0.0; 3], [1.0, 0.0, 1.0], false),
        ("mesh_obj", "shoebox.obj", 24, 12, [0.0; 3], [2.0, 1.5, 3.0], false),
        ("mesh_ply", "ascii.ply", 3, 1, [0.0; 3], [1.0, 0.0, 1.0], true),
        ("mesh_ply", "big_endian.ply", 3, 1, [0.0; 3], [1.0, 0.0, 1.0], false),
        ("mesh_ply", "quad.ply", 4, 2, [0.0; 3], [1.0, 0.0, 1.0], false),
        ("mesh_ply", "shoebox.ply", 24, 12, [0.0; 3], [2.0, 1.5, 3.0], false),
        ("mesh_gltf", "box.glb", 8, 12, [-0.5, -1.0, -1.5], [0.5, 1.0, 1.5], false),
        ("mesh_gltf", "box.gltf", 8, 12, [-0.5, -1.0, -1.5], [0.5, 1.0, 1.5], false),
        // The 1 × 2 × 3 box moved by +1 m in x, and an icosahedron of radius 1 at the origin.
        ("mesh_gltf", "two_nodes.glb", 20, 32, [-0.850_650_8, -1.0, -1.5], [1.5, 1.0, 1.5], false),
    ];
    for target in ["mesh_obj", "mesh_ply", "mesh_gltf"] {
        let listed = expected.iter().filter(|e| e.0 == target).count();
        assert_eq!(inputs("seeds", target).len(), listed, "seeds of {target} not all listed here");
    }
    for (target, file, vertices, triangles, min, max, colours) in expected {
        let parse: Parse = match target {
            "mesh_obj" => parse_obj,
            "mesh_ply" => parse_ply,
            _ => parse_gltf,
        };
        let path = Path::new(env!("CARGO_MANIFEST_DIR")).join("fuzz/seeds").join(target).join(file);
        let mesh = parse(&std::fs::read(&path).unwrap(), &path).unwrap_or_else(|e| panic!("{file}: {e}"));
        assert_eq!((mesh.positions.len(), mesh.triangles.len()), (vertices, triangles), "{file}");
        assert_eq!(mesh.triangle_materials.len(), triangles, "{file}");
        let bounds = mesh.bounds();
        for axis in 0..3 {
            assert!((bounds.min.to_array()[axis] - min[axis]).abs() < 1e-5, "{file}: {bounds:?}");
            assert!((bounds.max.to_array()[axis] - max[axis]).abs() < 1e-5, "{file}: {bounds:?}");
        }
        assert_eq!(mesh.vertex_colors.is_some(), colours, "{file}");
    }
}

#[test]
fn the_seed_wavs_decode_to_the_tone_make_seeds_wrote() {
    // 200 frames of 0.5·sin(2π·440 Hz·n / 8 kHz) in every channel: mixed to mono, the tone again,
    // within the quantisation of the sample format (8-bit: make_seeds.py truncates (x + 1)·127.5 to
    // an integer and the decoder maps u to (u − 128)/128, up to 2/128 off).
    let files = inputs("seeds", "wav");
    assert_eq!(files.len(), 9);
    for path in files {
        let name = path.file_name().unwrap().to_string_lossy().into_owned();
        let (samples, rate) = avsim::audio::parse_wav(&std::fs::read(&path).unwrap(), &path).unwrap();
        assert_eq!(rate, if name == "float32.wav" { 16_000 } else { 8_000 }, "{name}");
        assert_eq!(samples.len(), 200, "{name}");
        let tolerance = if name.starts_with("pcm8") { 2.0 / 128.0 } else { 1e-4 };
        for (n, &s) in samples.iter().enumerate() {
            let tone = 0.5 * (2.0 * std::f32::consts::PI * 440.0 * n as f32 / 8000.0).sin();
            assert!((s - tone).abs() <= tolerance, "{name}[{n}] = {s}, tone {tone}");
        }
    }
}

#[test]
fn the_seed_configs_and_datasets_parse_to_their_values() {
    use avsim::task::{EnvConfig, TaskKind};
    let config = |name: &str| {
        let path = Path::new(env!("CARGO_MANIFEST_DIR")).join("fuzz/seeds/env_config").join(name);
        EnvConfig::from_json(&std::fs::read_to_string(path).unwrap()).unwrap_or_else(|e| panic!("{name}: {e}"))
    };
    assert_eq!(inputs("seeds", "env_config").len(), 8);
    assert_eq!(config("config0.json"), EnvConfig::default());
    let c = config("config2.json");
    assert_eq!((c.task, c.width, c.height, c.hfov, c.sample_rate), (TaskKind::AudioPointGoal, 64, 48, 70.0, 44_100));
    let c = config("config6.json");
    assert_eq!((c.precompute, c.field_cache_entries, c.frame_cache_mb, c.rir_cache_mb), (false, 3, 1, 1));
    for i in [1, 3, 4, 5, 7] {
        assert_ne!(config(&format!("config{i}.json")), EnvConfig::default(), "config{i}.json");
    }

    let dataset = |name: &str| {
        let path = Path::new(env!("CARGO_MANIFEST_DIR")).join("fuzz/seeds/episode_dataset").join(name);
        let file = std::fs::File::open(&path).unwrap();
        avsim::task::parse_dataset(std::io::BufReader::new(file), &path).unwrap_or_else(|e| panic!("{name}: {e}"))
    };
    let three = dataset("three.jsonl");
    let starts: Vec<(u32, u8, u32)> = three.iter().map(|e| (e.start_node, e.start_heading, e.goal_node)).collect();
    assert_eq!(starts, [(4, 3, 49), (24, 0, 11), (173, 0, 42)]);
    assert_eq!(three[2].scene, "replica-1000000");
    assert_eq!((three[0].geodesic_distance_m, three[0].oracle_action_count), (10.5, 29));
    // Blank and whitespace-only lines are skipped: the first two episodes of three.jsonl.
    assert_eq!(dataset("blank_lines.jsonl"), three[..2]);
}

#[test]
fn the_soundspaces_seeds_parse_to_what_make_seeds_wrote() {
    use avsim::soundspaces::{episodes::parse_episodes, pickle::parse_graph, points::parse_points, Dataset};
    // A 3 × 3 grid 0.5 m apart without its centre node 4: 8 nodes, 8 edges around the ring.
    let graphs = inputs("seeds", "soundspaces_graph");
    assert_eq!(graphs.len(), 4);
    for path in graphs {
        let g = parse_graph(&std::fs::read(&path).unwrap(), &path).unwrap();
        assert_eq!(g.nodes, vec![0, 1, 2, 3, 5, 6, 7, 8], "{}", path.display());
        assert_eq!(g.edges, vec![(0, 1), (0, 3), (1, 2), (2, 5), (3, 6), (5, 8), (6, 7), (7, 8)]);
        assert_eq!(g.points[6], Some([0.5, 0.0, -1.0]), "node 7 at habitat (0.5, 0, −1)");
    }
    for path in inputs("seeds", "soundspaces_points") {
        let points = parse_points(&std::fs::read(&path).unwrap(), &path).unwrap();
        assert_eq!(points.len(), 9, "{}", path.display());
        assert_eq!(points[7].mesh, [0.5, 1.0, 1.5528907]);
    }
    let path = inputs("seeds", "soundspaces_episodes").into_iter().find(|p| p.ends_with("one.json")).unwrap();
    let episodes = parse_episodes(&std::fs::read(&path).unwrap(), &path, Dataset::Replica).unwrap();
    assert_eq!((episodes[0].scene.as_str(), episodes[0].start_heading.index()), ("room_0", 2));
}
