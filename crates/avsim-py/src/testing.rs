//! `avsim._native._testing`: every hidden hook for tests and benchmarks, in one submodule that is
//! not in `__all__` (so neither `from avsim._native import *` nor `avsim` exposes it). Nothing
//! user-facing calls these; they may change without notice.

use crate::acoustics::{config, stereo};
use crate::args;
use crate::env::PyBatchEnv;
use crate::errors::{rate_hz, IntoPyResult};
use crate::scene::PyScene;
use avsim::acoustics::AcousticField;
use avsim::scene::{Scene, SceneSource};
use avsim::testing::{acoustics, audio};
use numpy::{PyArray1, PyArray2, PyArray3, PyArray4, PyArrayMethods, PyReadonlyArray2};
use pyo3::exceptions::PyValueError;
use pyo3::prelude::*;
use pyo3::types::PyDict;
use std::sync::Arc;

// --- rays and meshes -------------------------------------------------------------------------

/// Triangles as an `(M, 3)` uint32 array (any memory layout), named `triangles` in errors.
fn triangle_rows(a: &PyReadonlyArray2<'_, u32>) -> PyResult<Vec<[u32; 3]>> {
    let view = a.as_array();
    if view.ncols() != 3 {
        let shape = view.shape().to_vec();
        return Err(PyValueError::new_err(format!("invalid triangles = array of shape {shape:?}: expected (M, 3)")));
    }
    Ok(view.rows().into_iter().map(|r| [r[0], r[1], r[2]]).collect())
}

/// Benchmark/test hook: hit distances (metres, `inf` for a miss) of N rays, `origins` and unit
/// `dirs` float32 arrays of shape (N, 3), on `num_threads` threads, GIL released.
#[pyfunction]
#[pyo3(signature = (scene, origins, dirs, num_threads=1, max_distance=f32::INFINITY))]
fn cast_rays<'py>(
    py: Python<'py>,
    scene: &PyScene,
    origins: &Bound<'py, PyAny>,
    dirs: &Bound<'py, PyAny>,
    num_threads: usize,
    max_distance: f32,
) -> PyResult<Bound<'py, PyArray1<f32>>> {
    let origins = args::rows::<3>(origins, "origins", "an (N, 3) array of points in metres")?;
    let dirs = args::rows::<3>(dirs, "dirs", "an (N, 3) array of unit directions")?;
    let scene = scene.inner.clone();
    let mut out = vec![0.0f32; dirs.len()];
    crate::pool::detach(py, || scene.rays.cast_distances(&origins, &dirs, max_distance, num_threads, &mut out)).py()?;
    Ok(PyArray1::from_vec(py, out))
}

/// Test hook: a scene from `vertices` (N, 3) float32 metres and `triangles` (M, 3) uint32, one
/// grey plaster material.
#[pyfunction]
fn scene_from_arrays(
    py: Python<'_>,
    vertices: &Bound<'_, PyAny>,
    triangles: PyReadonlyArray2<'_, u32>,
) -> PyResult<PyScene> {
    let positions = args::points(vertices, "vertices")?;
    let triangles = triangle_rows(&triangles)?;
    let scene = crate::pool::detach(py, || {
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
fn box_apartment_arrays<'py>(
    py: Python<'py>,
    seed: u64,
    furniture_per_room: usize,
) -> PyResult<(Bound<'py, PyAny>, Bound<'py, PyAny>)> {
    let furniture_per_room = furniture_per_room.min(100);
    let mesh = crate::pool::detach(py, || Ok(avsim::testing::box_apartment(seed, furniture_per_room))).py()?;
    let (nv, nt) = (mesh.positions.len(), mesh.triangles.len());
    let v: Vec<f32> = mesh.positions.iter().flat_map(|p| p.to_array()).collect();
    let t: Vec<u32> = mesh.triangles.iter().flatten().copied().collect();
    Ok((PyArray1::from_vec(py, v).reshape([nv, 3])?.into_any(), PyArray1::from_vec(py, t).reshape([nt, 3])?.into_any()))
}

// --- per-step audio --------------------------------------------------------------------------

/// Test hook: second `t` heard through `rir` (2, L) of the looped `sound_samples` → (2, sample_rate)
/// (`avsim::testing::audio::step_audio`).
#[pyfunction]
fn step_audio<'py>(
    py: Python<'py>,
    sound_samples: &Bound<'py, PyAny>,
    rir: &Bound<'py, PyAny>,
    t: u64,
    sample_rate: i64,
) -> PyResult<Bound<'py, PyArray2<f32>>> {
    let rate = rate_hz("sample_rate", sample_rate)?;
    let sound = args::mono(sound_samples, "sound_samples")?;
    let (left, right) = args::two_channels(rir, "rir")?;
    let out = crate::pool::detach(py, || audio::step_audio(&sound, &left, &right, t, rate)).py()?;
    PyArray1::from_vec(py, out).reshape([2, rate as usize])
}

/// Benchmark hook: runs `num_steps` steps t = 0 … num_steps−1 as an env does → the last
/// spectrogram (`avsim::testing::audio::step_audio_loop`).
#[pyfunction]
fn step_audio_loop<'py>(
    py: Python<'py>,
    sound_samples: &Bound<'py, PyAny>,
    rir: &Bound<'py, PyAny>,
    num_steps: u64,
    sample_rate: i64,
) -> PyResult<Bound<'py, PyArray3<f32>>> {
    let rate = rate_hz("sample_rate", sample_rate)?;
    let sound = args::mono(sound_samples, "sound_samples")?;
    let (left, right) = args::two_channels(rir, "rir")?;
    let (out, shape) =
        crate::pool::detach(py, || audio::step_audio_loop(&sound, &left, &right, num_steps, rate)).py()?;
    PyArray1::from_vec(py, out).reshape([shape.0, shape.1, shape.2])
}

// --- acoustics -------------------------------------------------------------------------------

/// Benchmark hook: traces one source to all `receivers`, then synthesises every receiver at
/// each of `yaws`. Returns a dict: `trace_s`, `synth_s` (mean seconds per synthesis), `bytes`,
/// `bytes_per_receiver`, `reflections`, `drr_db` (direct-to-reverberant ratio at 1 kHz per
/// receiver, float32 array), `rir0` (receiver 0 at the first yaw, (2, L) float32), `rt60_1khz`
/// (Schroeder T30 of the 1 kHz band of the left ear, for the first `rt60_receivers` receivers; NaN
/// where the decay is too short to fit).
#[pyfunction]
#[pyo3(signature = (scene, source, receivers, quality="fast", num_rays=None, yaws=vec![0.0, 90.0, 180.0, 270.0], sample_rate=16000, seed=None, rt60_receivers=0))]
#[allow(clippy::too_many_arguments)]
fn acoustic_field_stats<'py>(
    py: Python<'py>,
    scene: &PyScene,
    source: &Bound<'py, PyAny>,
    receivers: &Bound<'py, PyAny>,
    quality: &str,
    num_rays: Option<u32>,
    yaws: Vec<f32>,
    sample_rate: i64,
    seed: Option<u64>,
    rt60_receivers: usize,
) -> PyResult<Bound<'py, PyDict>> {
    let rate = rate_hz("sample_rate", sample_rate)?;
    let config = config(quality, num_rays, seed)?;
    let scene = scene.inner.clone();
    let (source, receivers) = (args::point(source, "source")?, args::points(receivers, "receivers")?);
    let stats = crate::pool::detach(py, || {
        acoustics::field_stats(&scene, source, &receivers, &config, &yaws, rate, rt60_receivers)
    })
    .py()?;
    let d = PyDict::new(py);
    d.set_item("trace_s", stats.trace_s)?;
    d.set_item("synth_s", stats.synth_s)?;
    d.set_item("bytes", stats.field.bytes())?;
    d.set_item("bytes_per_receiver", AcousticField::bytes_per_receiver(&config))?;
    d.set_item("reflections", stats.field.reflections())?;
    d.set_item("drr_db", PyArray1::from_vec(py, stats.drr_db))?;
    d.set_item("rir0", stereo(py, stats.rir0.left, stats.rir0.right)?)?;
    d.set_item("rt60_1khz", PyArray1::from_vec(py, stats.rt60_1khz_s))?;
    Ok(d)
}

// --- the batch -------------------------------------------------------------------------------

/// Benchmark hook: the source-pool nodes of `env`'s scene `scene` (a name such as
/// `replica-1000000`).
#[pyfunction]
fn source_nodes(env: PyRef<'_, PyBatchEnv>, scene: &str) -> PyResult<Vec<u32>> {
    let world = env.inner.world();
    let assets = world.scene(world.scene_index(scene).py()?).py()?;
    Ok(assets.source_nodes.clone())
}

/// Benchmark hook: every binaural RIR of the source above `goal_node` in `env`'s scene `scene`,
/// float32 of shape (num_nodes, 4 headings, 2 ears, L), the same RIRs the envs hear.
#[pyfunction]
fn goal_rirs<'py>(
    py: Python<'py>,
    env: PyRef<'py, PyBatchEnv>,
    scene: &str,
    goal_node: u32,
) -> PyResult<Bound<'py, PyArray4<f32>>> {
    let world = env.inner.world();
    let index = world.scene_index(scene).py()?;
    let (data, nodes, len) = crate::pool::detach(py, || world.goal_rirs(index, goal_node)).py()?;
    PyArray1::from_vec(py, data).reshape([nodes, 4, 2, len])
}

/// Adds the `_testing` submodule to `parent` as an attribute only (not to `__all__`), and to
/// `sys.modules` so that `import avsim._native._testing` works too.
pub fn register(parent: &Bound<'_, PyModule>) -> PyResult<()> {
    let py = parent.py();
    let m = PyModule::new(py, "_testing")?;
    m.add_function(wrap_pyfunction!(cast_rays, &m)?)?;
    m.add_function(wrap_pyfunction!(scene_from_arrays, &m)?)?;
    m.add_function(wrap_pyfunction!(box_apartment_arrays, &m)?)?;
    m.add_function(wrap_pyfunction!(step_audio, &m)?)?;
    m.add_function(wrap_pyfunction!(step_audio_loop, &m)?)?;
    m.add_function(wrap_pyfunction!(acoustic_field_stats, &m)?)?;
    m.add_function(wrap_pyfunction!(source_nodes, &m)?)?;
    m.add_function(wrap_pyfunction!(goal_rirs, &m)?)?;
    parent.setattr("_testing", &m)?;
    py.import("sys")?.getattr("modules")?.set_item("avsim._native._testing", &m)?;
    Ok(())
}
