//! Python surface of `avsim::acoustics`: `binaural_rir` and `direct_to_reverberant_ratio`. (The
//! benchmark hook `acoustic_field_stats` is in [`crate::testing`].)

use crate::errors::{rate_hz, IntoPyResult};
use crate::scene::PyScene;
use avsim::acoustics::{AcousticConfig, AcousticField};
use avsim::geometry::BAND_1KHZ;
use numpy::{PyArray1, PyArray2, PyArrayMethods};
use pyo3::prelude::*;

/// The quality preset, with the ray count and seed overridden where given.
pub(crate) fn config(quality: &str, num_rays: Option<u32>, seed: Option<u64>) -> PyResult<AcousticConfig> {
    let mut c = AcousticConfig::preset(quality).py()?;
    if let Some(n) = num_rays {
        c.num_rays = n;
    }
    if let Some(s) = seed {
        c.seed = s;
    }
    Ok(c)
}

/// A (2, N) float32 array from two channels.
pub(crate) fn stereo<'py>(py: Python<'py>, left: Vec<f32>, mut right: Vec<f32>) -> PyResult<Bound<'py, PyArray2<f32>>> {
    let n = left.len();
    let mut both = left;
    both.append(&mut right);
    PyArray1::from_vec(py, both).reshape([2, n])
}

/// Binaural room impulse response (2, L) float32 — channel 0 the left ear — for a listener at
/// `receiver` (ear height, metres) facing `yaw` degrees (0 faces −z, 90 faces −x) hearing a source
/// at `source`, at `sample_rate` Hz. `quality` is "accurate" (validation, ~20k rays) or "fast".
/// Points are 3 numbers each (tuples, lists or numpy arrays).
#[pyfunction]
#[pyo3(signature = (scene, source, receiver, yaw, sample_rate=16000, quality="accurate"))]
fn binaural_rir<'py>(
    py: Python<'py>,
    scene: &PyScene,
    source: &Bound<'py, PyAny>,
    receiver: &Bound<'py, PyAny>,
    yaw: f32,
    sample_rate: i64,
    quality: &str,
) -> PyResult<Bound<'py, PyArray2<f32>>> {
    let (source, receiver) = (crate::args::point(source, "source")?, crate::args::point(receiver, "receiver")?);
    let rate = rate_hz("sample_rate", sample_rate)?;
    let config = config(quality, None, None)?;
    let scene = scene.inner.clone();
    let rir = crate::pool::detach(py, || avsim::acoustics::binaural_rir(&scene, source, receiver, yaw, rate, &config))
        .py()?;
    stereo(py, rir.left, rir.right)
}

/// Direct-to-reverberant ratio in dB at 1 kHz (N,) float32 at each of `receivers` (ear height,
/// metres) for a source at `source`, from one trace of the field (`quality` "accurate" or
/// "fast"); −inf where the direct path is occluded. `receivers` is an (N, 3) array or a list of
/// points.
#[pyfunction]
#[pyo3(signature = (scene, source, receivers, quality="accurate"))]
fn direct_to_reverberant_ratio<'py>(
    py: Python<'py>,
    scene: &PyScene,
    source: &Bound<'py, PyAny>,
    receivers: &Bound<'py, PyAny>,
    quality: &str,
) -> PyResult<Bound<'py, PyArray1<f32>>> {
    let source = crate::args::point(source, "source")?;
    let receivers = crate::args::points(receivers, "receivers")?;
    let config = config(quality, None, None)?;
    let scene = scene.inner.clone();
    let drr = crate::pool::detach(py, || -> avsim::Result<Vec<f32>> {
        let field = AcousticField::trace(&scene, source, &receivers, &config)?;
        Ok((0..field.num_receivers()).map(|i| field.direct_to_reverberant_db(i, BAND_1KHZ)).collect())
    })
    .py()?;
    Ok(PyArray1::from_vec(py, drr))
}

pub fn register(m: &Bound<'_, PyModule>) -> PyResult<()> {
    m.add_function(wrap_pyfunction!(binaural_rir, m)?)?;
    m.add_function(wrap_pyfunction!(direct_to_reverberant_ratio, m)?)?;
    Ok(())
}
