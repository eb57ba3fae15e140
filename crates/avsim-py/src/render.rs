//! Python surface of `avsim::render`: `Scene.render` (its method body lives in `scene.rs` and calls
//! [`scene_render`]) and hidden benchmark/test hooks `_cast_rays`, `_scene_from_arrays`,
//! `_box_apartment_arrays`.

use crate::errors::IntoPyResult;
use crate::scene::PyScene;
use avsim::render::{render, CameraSpec, Sensors};
use avsim::scene::{Scene, SceneSource};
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
fn rows3<T: numpy::Element + Copy>(name: &'static str, a: &PyReadonlyArray2<'_, T>) -> PyResult<Vec<[T; 3]>> {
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

/// Benchmark/test hook: hit distances (metres, `inf` for a miss) of N rays, `origins` and unit
/// `dirs` float32 arrays of shape (N, 3), on `num_threads` threads, GIL released.
#[pyfunction]
#[pyo3(signature = (scene, origins, dirs, num_threads=1, max_distance=f32::INFINITY))]
fn _cast_rays<'py>(
    py: Python<'py>,
    scene: &PyScene,
    origins: PyReadonlyArray2<'py, f32>,
    dirs: PyReadonlyArray2<'py, f32>,
    num_threads: usize,
    max_distance: f32,
) -> PyResult<Bound<'py, PyArray1<f32>>> {
    let origins = rows3("origins", &origins)?;
    let dirs = rows3("dirs", &dirs)?;
    let scene = scene.inner.clone();
    let mut out = vec![0.0f32; dirs.len()];
    py.detach(|| scene.rays.cast_distances(&origins, &dirs, max_distance, num_threads, &mut out)).py()?;
    Ok(PyArray1::from_vec(py, out))
}

/// Test hook: a scene from `vertices` (N, 3) float32 metres and `triangles` (M, 3) uint32, one
/// grey plaster material.
#[pyfunction]
fn _scene_from_arrays(
    py: Python<'_>,
    vertices: PyReadonlyArray2<'_, f32>,
    triangles: PyReadonlyArray2<'_, u32>,
) -> PyResult<PyScene> {
    let positions: Vec<Vec3> = rows3("vertices", &vertices)?.into_iter().map(Vec3::from_array).collect();
    let triangles = rows3("triangles", &triangles)?;
    let scene = py
        .detach(|| {
            let mut mesh = avsim::geometry::TriangleMesh::default();
            let m = mesh.add_material(avsim::geometry::MaterialKind::Plaster.material());
            mesh.triangle_materials = vec![m; triangles.len()];
            mesh.positions = positions;
            mesh.triangles = triangles;
            Scene::from_mesh(mesh, SceneSource::Mesh, vec![])
        })
        .py()?;
    Ok(PyScene { inner: Arc::new(scene) })
}

/// Benchmark hook: the box apartment fixture as (vertices (N, 3) float32, triangles (M, 3) uint32).
#[pyfunction]
#[pyo3(signature = (seed=0, furniture_per_room=7))]
fn _box_apartment_arrays<'py>(
    py: Python<'py>,
    seed: u64,
    furniture_per_room: usize,
) -> PyResult<(Bound<'py, PyAny>, Bound<'py, PyAny>)> {
    let furniture_per_room = furniture_per_room.min(100);
    let mesh = py.detach(|| avsim::render::fixture::box_apartment(seed, furniture_per_room));
    let (nv, nt) = (mesh.positions.len(), mesh.triangles.len());
    let v: Vec<f32> = mesh.positions.iter().flat_map(|p| p.to_array()).collect();
    let t: Vec<u32> = mesh.triangles.iter().flatten().copied().collect();
    Ok((PyArray1::from_vec(py, v).reshape([nv, 3])?.into_any(), PyArray1::from_vec(py, t).reshape([nt, 3])?.into_any()))
}

pub fn register(m: &Bound<'_, PyModule>) -> PyResult<()> {
    // Hidden hooks: set as attributes, so they stay out of `__all__` (and out of `avsim.*`).
    m.setattr("_cast_rays", wrap_pyfunction!(_cast_rays, m)?)?;
    m.setattr("_scene_from_arrays", wrap_pyfunction!(_scene_from_arrays, m)?)?;
    m.setattr("_box_apartment_arrays", wrap_pyfunction!(_box_apartment_arrays, m)?)?;
    Ok(())
}
