//! Fuzz target `soundspaces_episodes`: see `avsim::testing::fuzz::soundspaces_episodes` (also replayed by `tests/fuzz_corpus.rs`).
#![no_main]

libfuzzer_sys::fuzz_target!(|data: &[u8]| avsim::testing::fuzz::soundspaces_episodes(data));
