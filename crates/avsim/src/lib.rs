//! # avsim — audio-visual navigation simulator
//!
//! Procedural indoor scenes and real meshes, a grid navigation graph, depth/RGB by raycasting,
//! geometric room acoustics that produce binaural impulse responses, FFT convolution and
//! spectrograms, the AudioGoal task with SoundSpaces 1.0 semantics, and a batch of environments
//! stepped in parallel with rayon.
//!
//! Conventions shared by every module (see `DESIGN.md` §3):
//! - units are metres, seconds and Hz;
//! - right-handed, **y up**; agent yaw in degrees, 0 faces −z, +90 faces −x (a left turn adds 90);
//! - every random choice draws from a seeded [`rand_chacha::ChaCha8Rng`];
//! - nothing a user controls may panic: fallible calls return [`Result`].
//!
//! Data flows one way: `geometry → scene → nav / render / acoustics → audio → task → batch`.
#![warn(missing_docs)]

pub mod acoustics;
pub mod audio;
pub mod batch;
pub mod error;
pub mod geometry;
pub mod math;
pub mod nav;
pub mod render;
pub mod scene;
pub mod task;

pub use error::{Error, Result};
pub use math::{Aabb, Vec3};
