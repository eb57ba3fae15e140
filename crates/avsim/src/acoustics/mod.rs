//! Geometric room acoustics: source-centric tracing, energy fields, binaural synthesis.
