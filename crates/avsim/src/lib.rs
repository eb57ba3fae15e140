//! # avsim — audio-visual navigation simulator
//!
//! Procedural indoor scenes and real meshes, a grid navigation graph, depth/RGB by raycasting,
//! geometric room acoustics that produce binaural impulse responses, FFT convolution and
//! spectrograms, the AudioGoal task with SoundSpaces 1.0 semantics, and a batch of environments
//! stepped in parallel with rayon.
//!
//! Conventions shared by every module (`docs/ARCHITECTURE.md`, "Conventions"):
//! - units are metres, seconds and Hz;
//! - right-handed, **y up**; agent yaw in degrees, 0 faces −z, +90 faces −x (a left turn adds 90);
//! - every random choice draws from a seeded [`rand_chacha::ChaCha8Rng`];
//! - nothing a user controls may panic: fallible calls return [`Result`].
//!
//! Data flows one way (`docs/ARCHITECTURE.md`, "Layers"): `geometry → scene → nav / render /
//! acoustics`, and `audio` beside them (it depends on nothing else); `maps` (AV-WaN's maps and
//! planner) builds on `render` and `nav`; `task` uses all of them, and `batch` runs the task.
//! `cache`, `seed`, `hash`, `split`, `math` and `error` are shared by every layer.
#![warn(missing_docs)]

pub mod acoustics;
pub mod audio;
pub mod batch;
pub mod cache;
pub mod error;
pub mod geometry;
pub mod hash;
pub mod maps;
pub mod math;
pub mod nav;
pub mod render;
pub mod scene;
pub mod seed;
pub mod soundspaces;
pub mod split;
pub mod task;
#[cfg(feature = "test-support")]
pub mod testing;

pub use error::{Error, Result};
pub use math::{Aabb, Vec3};
