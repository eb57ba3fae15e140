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

#[test]
fn the_seed_inputs_are_accepted_by_their_readers() {
    // The seeds must be valid files, or the fuzzers start from nothing: each parses.
    use avsim::geometry::{gltf::parse_gltf, obj::parse_obj, ply::parse_ply};
    for (target, parse) in
        [("mesh_obj", parse_obj as fn(&[u8], &Path) -> _), ("mesh_ply", parse_ply), ("mesh_gltf", parse_gltf)]
    {
        for path in inputs("seeds", target) {
            let data = std::fs::read(&path).unwrap();
            assert!(parse(&data, &path).is_ok(), "{} does not parse", path.display());
        }
    }
    for path in inputs("seeds", "wav") {
        assert!(avsim::audio::parse_wav(&std::fs::read(&path).unwrap(), &path).is_ok(), "{}", path.display());
    }
    for path in inputs("seeds", "env_config") {
        let text = std::fs::read_to_string(&path).unwrap();
        assert!(avsim::task::EnvConfig::from_json(&text).is_ok(), "{}", path.display());
    }
    for path in inputs("seeds", "episode_dataset") {
        let file = std::fs::File::open(&path).unwrap();
        assert!(avsim::task::parse_dataset(std::io::BufReader::new(file), &path).is_ok(), "{}", path.display());
    }
}
