//! Fuzz target `env_config`: see `avsim::testing::fuzz::env_config` (also replayed by `tests/fuzz_corpus.rs`).
#![no_main]

libfuzzer_sys::fuzz_target!(|data: &[u8]| avsim::testing::fuzz::env_config(data));
