//! Python surface of `avsim::acoustics`: `binaural_rir`, and a hidden hook for benchmarks.

use crate::errors::IntoPyResult;
use crate::scene::PyScene;
use avsim::acoustics::{AcousticConfig, AcousticField};
use avsim::Vec3;
use numpy::{PyArray1, PyArray2, PyArrayMethods};
use pyo3::exceptions::PyValueError;
use pyo3::prelude::*;
use pyo3::types::PyDict;

type Point3 = (f32, f32, f32);

fn vec3(p: Point3) -> Vec3 {
    Vec3::new(p.0, p.1, p.2)
}

/// Rejects absurd rates here (≤ 0, > 384 kHz) before the core checks its supported range.
fn sample_rate_u32(value: i64) -> PyResult<u32> {
    if value <= 0 || value > 384_000 {
        return Err(PyValueError::new_err(format!("invalid sample_rate = {value}: must lie in (0, 384000] Hz")));
    }
    Ok(value as u32)
}

fn config(quality: &str, num_rays: Option<u32>, seed: Option<u64>) -> PyResult<AcousticConfig> {
    let mut c = AcousticConfig::preset(quality).py()?;
    if let Some(n) = num_rays {
        c.num_rays = n;
    }
    if let Some(s) = seed {
        c.seed = s;
    }
    Ok(c)
}

fn stereo<'py>(py: Python<'py>, left: Vec<f32>, mut right: Vec<f32>) -> PyResult<Bound<'py, PyArray2<f32>>> {
    let n = left.len();
    let mut both = left;
    both.append(&mut right);
    PyArray1::from_vec(py, both).reshape([2, n])
}

/// Binaural room impulse response (2, L) float32 — channel 0 the left ear — for a listener at
/// `receiver` (ear height, metres) facing `yaw` degrees (0 faces −z, 90 faces −x) hearing a source
/// at `source`, at `sample_rate` Hz. `quality` is "accurate" (validation, ~20k rays) or "fast".
#[pyfunction]
#[pyo3(signature = (scene, source, receiver, yaw, sample_rate=16000, quality="accurate"))]
fn binaural_rir<'py>(
    py: Python<'py>,
    scene: &PyScene,
    source: Point3,
    receiver: Point3,
    yaw: f32,
    sample_rate: i64,
    quality: &str,
) -> PyResult<Bound<'py, PyArray2<f32>>> {
    let rate = sample_rate_u32(sample_rate)?;
    let config = config(quality, None, None)?;
    let scene = scene.inner.clone();
    let rir =
        py.detach(|| avsim::acoustics::binaural_rir(&scene, vec3(source), vec3(receiver), yaw, rate, &config)).py()?;
    stereo(py, rir.left, rir.right)
}

/// Hidden benchmark hook: traces one source to all `receivers`, then synthesises every receiver at
/// each of `yaws`. Returns a dict: `trace_s`, `synth_s` (mean seconds per synthesis), `bytes`,
/// `bytes_per_receiver`, `reflections`, `drr_db` (direct-to-reverberant ratio at 1 kHz per
/// receiver, float32 array), `rir0` (receiver 0 at the first yaw, (2, L) float32), `rt60_1khz`
/// (Schroeder T30 of the 1 kHz band of the left ear, for the first `rt60_receivers` receivers; NaN
/// where the decay is too short to fit).
#[pyfunction]
#[pyo3(signature = (scene, source, receivers, quality="fast", num_rays=None, yaws=vec![0.0, 90.0, 180.0, 270.0], sample_rate=16000, seed=None, rt60_receivers=0))]
#[allow(clippy::too_many_arguments)]
fn _acoustic_field_stats<'py>(
    py: Python<'py>,
    scene: &PyScene,
    source: Point3,
    receivers: Vec<Point3>,
    quality: &str,
    num_rays: Option<u32>,
    yaws: Vec<f32>,
    sample_rate: i64,
    seed: Option<u64>,
    rt60_receivers: usize,
) -> PyResult<Bound<'py, PyDict>> {
    let rate = sample_rate_u32(sample_rate)?;
    let config = config(quality, num_rays, seed)?;
    if yaws.is_empty() {
        return Err(PyValueError::new_err("invalid yaws = []: need at least one heading"));
    }
    let scene = scene.inner.clone();
    let receivers: Vec<Vec3> = receivers.into_iter().map(vec3).collect();
    let (field, trace_s, synth_s, rir0, rt60) = py
        .detach(|| -> avsim::Result<_> {
            let t0 = std::time::Instant::now();
            let field = AcousticField::trace(&scene, vec3(source), &receivers, &config)?;
            let trace_s = t0.elapsed().as_secs_f64();
            let rir0 = field.binaural_rir(0, yaws[0], rate)?;
            let t1 = std::time::Instant::now();
            for i in 0..field.num_receivers() {
                for &yaw in &yaws {
                    std::hint::black_box(field.binaural_rir(i, yaw, rate)?);
                }
            }
            let synth_s = t1.elapsed().as_secs_f64() / (field.num_receivers() * yaws.len()) as f64;
            let mut rt60 = Vec::new();
            for i in 0..rt60_receivers.min(field.num_receivers()) {
                let left = field.binaural_rir(i, yaws[0], rate)?.left;
                let band = avsim::acoustics::bands::band_filter(&left, rate, 3);
                rt60.push(avsim::acoustics::metrics::schroeder_rt60(&band, rate, 30.0).unwrap_or(f32::NAN));
            }
            Ok((field, trace_s, synth_s, rir0, rt60))
        })
        .py()?;
    let d = PyDict::new(py);
    d.set_item("trace_s", trace_s)?;
    d.set_item("synth_s", synth_s)?;
    d.set_item("bytes", field.bytes())?;
    d.set_item("bytes_per_receiver", AcousticField::bytes_per_receiver(&config))?;
    d.set_item("reflections", field.reflections())?;
    let drr: Vec<f32> = (0..field.num_receivers()).map(|i| field.direct_to_reverberant_db(i, 3)).collect();
    d.set_item("drr_db", PyArray1::from_vec(py, drr))?;
    d.set_item("rir0", stereo(py, rir0.left, rir0.right)?)?;
    d.set_item("rt60_1khz", PyArray1::from_vec(py, rt60))?;
    Ok(d)
}

pub fn register(m: &Bound<'_, PyModule>) -> PyResult<()> {
    m.add_function(wrap_pyfunction!(binaural_rir, m)?)?;
    m.add_function(wrap_pyfunction!(_acoustic_field_stats, m)?)?;
    Ok(())
}
