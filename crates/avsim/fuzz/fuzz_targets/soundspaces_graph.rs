//! Fuzz target `soundspaces_graph`: see `avsim::testing::fuzz::soundspaces_graph` (also replayed by `tests/fuzz_corpus.rs`).
#![no_main]

libfuzzer_sys::fuzz_target!(|data: &[u8]| avsim::testing::fuzz::soundspaces_graph(data));
