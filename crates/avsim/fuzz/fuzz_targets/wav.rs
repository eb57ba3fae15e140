//! Fuzz target `wav`: see `avsim::testing::fuzz::wav` (also replayed by `tests/fuzz_corpus.rs`).
#![no_main]

libfuzzer_sys::fuzz_target!(|data: &[u8]| avsim::testing::fuzz::wav(data));
