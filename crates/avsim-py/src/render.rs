//! Python surface of `avsim::render`: `Scene.render` (its method body lives in `scene.rs` and calls
//! [`scene_render`]). (The ray and mesh hooks for tests and benchmarks are in [`crate::testing`].)

use crate::errors::IntoPyResult;
use avsim::render::{render, CameraSpec, Sensors};
use avsim::scene::Scene;
use avsim::{Error, Vec3};
use numpy::{PyArray1, PyArrayMethods, PyReadonlyArray2, PyUntypedArrayMethods};
use pyo3::prelude::*;
use pyo3::types::PyDict;
use std::sync::Arc;

/// `Scene.render(position, yaw, width, height, hfov)` → `{"depth": (H, W) float32 metres,
/// "rgb": (H, W, 3) uint8}`, rendered with the GIL released.
pub fn scene_render<'py>(
    py: Python<'py>,
    scene: &Arc<Scene>,
    position: (f32, f32, f32),
    yaw: f32,
    width: i64,
    height: i64,
    hfov: f64,
) -> PyResult<Bound<'py, PyDict>> {
    let camera = CameraSpec::from_user(width, height, hfov).py()?;
    let eye = Vec3::new(position.0, position.1, position.2);
    let frame = py.detach(|| render(scene, eye, yaw, &camera, Sensors::BOTH)).py()?;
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

/// Rows of an `(N, 3)` array (any memory layout) as `[T; 3]`s (error naming `name` otherwise).
pub(crate) fn rows3<T: numpy::Element + Copy>(
    name: &'static str,
    a: &PyReadonlyArray2<'_, T>,
) -> PyResult<Vec<[T; 3]>> {
    let view = a.as_array();
    if view.ncols() != 3 {
        let shape = a.shape();
        return Err(Error::invalid(name, format!("array of shape {shape:?}"), "expected shape (N, 3)")).py();
    }
    match view.as_slice() {
        Some(flat) => Ok(flat.chunks_exact(3).map(|c| [c[0], c[1], c[2]]).collect()),
        None => Ok(view.rows().into_iter().map(|r| [r[0], r[1], r[2]]).collect()),
    }
}
