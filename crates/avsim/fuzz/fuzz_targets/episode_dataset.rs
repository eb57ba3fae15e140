//! Fuzz target `episode_dataset`: see `avsim::testing::fuzz::episode_dataset` (also replayed by `tests/fuzz_corpus.rs`).
#![no_main]

libfuzzer_sys::fuzz_target!(|data: &[u8]| avsim::testing::fuzz::episode_dataset(data));
