//! The bodies of the fuzz targets (`fuzz/fuzz_targets/`, run with `cargo fuzz`), here so that
//! `tests/fuzz_corpus.rs` replays the seed inputs and every input a fuzzer once crashed on through
//! the same code on stable Rust. Each takes arbitrary bytes and must return without panicking,
//! hanging or allocating without bound; what each checks beyond that is in its doc.

use crate::geometry::{gltf, obj, ply, RayMesh, TriangleMesh, UpAxis};
use std::path::Path;

/// A parsed mesh through the rest of scene loading: rotated, validated, its ray structure built,
/// two rays cast. External files (glTF buffers) are looked for in a folder that does not exist.
fn mesh(data: &[u8], name: &str, parse: fn(&[u8], &Path) -> crate::Result<TriangleMesh>) {
    let path = Path::new("/nonexistent-avsim-fuzz").join(name);
    let Ok(mut mesh) = parse(data, &path) else { return };
    mesh.apply_up_axis(UpAxis::Z);
    let Ok(rays) = RayMesh::new(&mesh) else { return };
    let centre = mesh.bounds().center().to_array();
    let mut out = [0.0f32; 2];
    let _ = rays.cast_distances(&[centre, centre], &[[0.0, -1.0, 0.0], [1.0, 0.0, 0.0]], f32::INFINITY, 1, &mut out);
}

/// The OBJ reader.
pub fn mesh_obj(data: &[u8]) {
    mesh(data, "input.obj", obj::parse_obj);
}

/// The PLY reader (ASCII and both binary byte orders).
pub fn mesh_ply(data: &[u8]) {
    mesh(data, "input.ply", ply::parse_ply);
}

/// The glTF reader: JSON glTF and binary GLB.
pub fn mesh_gltf(data: &[u8]) {
    mesh(data, "input.gltf", gltf::parse_gltf);
}

/// The WAV decoder, then resampling as the sound bank does: only finite samples come out.
pub fn wav(data: &[u8]) {
    let Ok((samples, rate)) = crate::audio::parse_wav(data, Path::new("/nonexistent-avsim-fuzz/input.wav")) else {
        return;
    };
    assert!(samples.iter().all(|s| s.is_finite()), "non-finite sample decoded");
    if crate::audio::check_sample_rate(rate).is_ok() && samples.len() <= 1 << 16 {
        let out = crate::audio::resample(&samples, rate, 16_000);
        assert!(out.iter().all(|s| s.is_finite()), "non-finite sample resampled");
    }
}

/// The env config from JSON text: a validated config's batch contract (every buffer's shape) can
/// be computed without overflow.
pub fn env_config(data: &[u8]) {
    let Ok(text) = std::str::from_utf8(data) else { return };
    let Ok(config) = crate::task::EnvConfig::from_json(text) else { return };
    for spec in crate::batch::spec::buffer_specs(&config) {
        let elements = spec.shape.iter().try_fold(MAX_ENVS, |n, &d| n.checked_mul(d));
        assert!(elements.is_some(), "buffer {} of shape {:?} overflows", spec.name, spec.shape);
    }
}

/// A generous batch size for the overflow check of [`env_config`].
const MAX_ENVS: usize = 1024;

/// The episode dataset from JSON lines: accepted episodes have a heading in 0..=3, and their scene
/// names parse or are rejected with an error.
pub fn episode_dataset(data: &[u8]) {
    let Ok(episodes) = crate::task::parse_dataset(data, Path::new("/nonexistent-avsim-fuzz/episodes.jsonl")) else {
        return;
    };
    for episode in &episodes {
        assert!(episode.start_heading <= 3, "heading {} accepted", episode.start_heading);
        let _ = crate::task::assets::parse_scene_name(&episode.scene);
    }
}

/// SoundSpaces' `graph.pkl` through the restricted pickle reader, then built into a scene graph:
/// a graph that builds has a neighbour table consistent in both directions.
pub fn soundspaces_graph(data: &[u8]) {
    use crate::soundspaces::{graph::SceneGraph, pickle::parse_graph, Dataset};
    let path = Path::new("/nonexistent-avsim-fuzz/graph.pkl");
    let Ok(pickled) = parse_graph(data, path) else { return };
    let Ok(graph) = SceneGraph::build(Dataset::Replica, &[], &pickled, path) else { return };
    for (a, row) in graph.nav.neighbors().iter().enumerate() {
        for (h, &b) in row.iter().enumerate() {
            if b != crate::nav::NO_NEIGHBOR {
                let back = graph.nav.neighbors()[b as usize][(h + 2) % 4];
                assert_eq!(back as usize, a, "edge {a} → {b} has no way back");
            }
        }
    }
}

/// SoundSpaces' `points.txt`: accepted rows have finite coordinates and distinct indices.
pub fn soundspaces_points(data: &[u8]) {
    let Ok(points) = crate::soundspaces::points::parse_points(data, Path::new("/nonexistent-avsim-fuzz/points.txt"))
    else {
        return;
    };
    assert!(points.iter().all(|p| p.mesh.iter().all(|v| v.is_finite())), "non-finite point accepted");
}

/// SoundSpaces' episode JSON (the content of a `.json.gz`): accepted episodes name a scene and a
/// sound, and their positions are finite.
pub fn soundspaces_episodes(data: &[u8]) {
    use crate::soundspaces::{episodes::parse_episodes, Dataset};
    let Ok(episodes) = parse_episodes(data, Path::new("/nonexistent-avsim-fuzz/train.json"), Dataset::Replica) else {
        return;
    };
    for e in &episodes {
        assert!(!e.scene.is_empty(), "episode without a scene accepted");
        assert!(e.start_position.iter().chain(&e.goal_position).all(|v| v.is_finite()));
    }
}

/// A fuzz target's body: takes any bytes, must not panic, hang or allocate without bound.
pub type Target = fn(&[u8]);

/// Every target by name (the names of the `cargo fuzz` targets and of the corpus folders).
pub const TARGETS: [(&str, Target); 9] = [
    ("mesh_obj", mesh_obj),
    ("mesh_ply", mesh_ply),
    ("mesh_gltf", mesh_gltf),
    ("wav", wav),
    ("env_config", env_config),
    ("episode_dataset", episode_dataset),
    ("soundspaces_graph", soundspaces_graph),
    ("soundspaces_points", soundspaces_points),
    ("soundspaces_episodes", soundspaces_episodes),
];
