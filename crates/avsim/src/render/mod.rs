//! Depth and RGB rendering by raycasting through a pinhole camera (`docs/ARCHITECTURE.md`, "Layers").
//!
//! - [`camera`]: [`CameraSpec`] (size, field of view, cached pixel rays) and [`Pose`];
//! - [`renderer`]: [`render_into`] and [`render`] producing [`Frame`]s;
//! - [`shading`]: albedo × procedural pattern × Lambert, to sRGB;

pub mod camera;
pub mod renderer;
pub mod shading;

pub use camera::{CameraSpec, Pose, MAX_IMAGE_SIZE};
pub use renderer::{render, render_into, Frame, Sensors, MAX_RENDER_DISTANCE_M};
