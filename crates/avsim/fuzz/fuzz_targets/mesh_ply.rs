//! Fuzz target `mesh_ply`: see `avsim::testing::fuzz::mesh_ply` (also replayed by `tests/fuzz_corpus.rs`).
#![no_main]

libfuzzer_sys::fuzz_target!(|data: &[u8]| avsim::testing::fuzz::mesh_ply(data));
