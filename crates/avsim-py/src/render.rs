//! Python surface of `avsim::render`: `Scene.render` (its method body lives in `scene.rs` and calls
//! [`scene_render`]). (The ray and mesh hooks for tests and benchmarks are in [`crate::testing`].)

use crate::errors::IntoPyResult;
use avsim::render::{render, CameraSpec, Sensors};
use avsim::scene::Scene;
use avsim::Vec3;
use numpy::{PyArray1, PyArrayMethods};
use pyo3::prelude::*;
use pyo3::types::PyDict;
use std::sync::Arc;

/// `Scene.render(position, yaw, width, height, hfov)` → `{"depth": (H, W) float32 metres,
/// "rgb": (H, W, 3) uint8}`, rendered with the GIL released.
pub fn scene_render<'py>(
    py: Python<'py>,
    scene: &Arc<Scene>,
    eye: Vec3,
    yaw: f32,
    width: i64,
    height: i64,
    hfov: f64,
) -> PyResult<Bound<'py, PyDict>> {
    let camera = CameraSpec::from_user(width, height, hfov).py()?;
    let frame = crate::pool::detach(py, || render(scene, eye, yaw, &camera, Sensors::BOTH)).py()?;
    let (h, w) = (camera.height() as usize, camera.width() as usize);
    let out = PyDict::new(py);
    if let Some(depth) = frame.depth {
        out.set_item("depth", PyArray1::from_vec(py, depth).reshape([h, w])?)?;
    }
    if let Some(rgb) = frame.rgb {
        out.set_item("rgb", PyArray1::from_vec(py, rgb).reshape([h, w, 3])?)?;
    }
    Ok(out)
}
