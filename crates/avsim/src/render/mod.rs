//! Depth and RGB rendering by raycasting through a pinhole camera (DESIGN.md §5).
//!
//! - [`camera`]: [`CameraSpec`] (size, field of view, cached pixel rays) and [`Pose`];
//! - [`renderer`]: [`render_into`], [`render`], [`render_many`] producing [`Frame`]s;
//! - [`shading`]: albedo × procedural pattern × Lambert, to sRGB;
//! - [`cache`]: [`FrameCache`], a bounded LRU of rendered frames shared between threads;
//! - [`fixture`]: a box-built apartment for benchmarks and tests.

pub mod cache;
pub mod camera;
pub mod fixture;
pub mod renderer;
pub mod shading;

pub use cache::FrameCache;
pub use camera::{CameraSpec, Pose, MAX_IMAGE_SIZE};
pub use renderer::{render, render_into, render_many, Frame, Sensors, MAX_RENDER_DISTANCE_M};
