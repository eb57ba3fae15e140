//! Python surface of `avsim::audio`: spectrogram, the sound bank, WAV loading. (The hooks for
//! tests and benchmarks of the per-step convolution are in [`crate::testing`].)

use crate::errors::{rate_hz, IntoPyResult};
use avsim::audio::{load_wav as core_load_wav, resample, SoundBank};
use numpy::{PyArray1, PyArray3, PyArrayMethods};
use pyo3::prelude::*;
use pyo3::types::PyDict;

/// The SoundSpaces spectrogram of a binaural waveform: `waveform` (2, N) float32 or float64 (any
/// layout, or nested lists) at
/// `sample_rate` Hz → (65, T, 2) float32: |STFT| (n_fft 512, hop 160, Hann window 400, centred),
/// 4×4 mean pooling, log1p. T = 26 for 1 s at 16 kHz, 69 at 44.1 kHz.
#[pyfunction]
#[pyo3(signature = (waveform, sample_rate))]
fn spectrogram<'py>(
    py: Python<'py>,
    waveform: &Bound<'py, PyAny>,
    sample_rate: i64,
) -> PyResult<Bound<'py, PyArray3<f32>>> {
    let rate = rate_hz("sample_rate", sample_rate)?;
    let (left, right) = crate::args::two_channels(waveform, "waveform")?;
    let (out, shape) = crate::pool::detach(py, || avsim::audio::spectrogram(&left, &right, rate)).py()?;
    PyArray1::from_vec(py, out).reshape([shape.0, shape.1, shape.2])
}

/// Names of the built-in sounds, all or those of `split` ("train", "val" or "test").
#[pyfunction]
#[pyo3(signature = (split=None))]
fn sound_names(split: Option<&str>) -> PyResult<Vec<String>> {
    let bank = SoundBank::builtin();
    let names = match split {
        None => bank.names(),
        Some(s) => bank.split(avsim::audio::Split::parse(s).py()?),
    };
    Ok(names.into_iter().map(str::to_string).collect())
}

/// Name, category and split of a built-in sound, as a dict.
#[pyfunction]
fn sound_info<'py>(py: Python<'py>, name: &str) -> PyResult<Bound<'py, PyDict>> {
    let info = SoundBank::builtin().info(name).py()?;
    let dict = PyDict::new(py);
    dict.set_item("name", info.name)?;
    dict.set_item("category", info.category)?;
    dict.set_item("split", info.split.as_str())?;
    Ok(dict)
}

/// Mono float32 samples of a built-in sound at `sample_rate` Hz (8 kHz – 192 kHz).
#[pyfunction]
#[pyo3(signature = (name, sample_rate=16_000))]
fn sound_samples<'py>(py: Python<'py>, name: &str, sample_rate: i64) -> PyResult<Bound<'py, PyArray1<f32>>> {
    let rate = rate_hz("sample_rate", sample_rate)?;
    let samples = crate::pool::detach(py, || SoundBank::builtin().samples(name, rate)).py()?;
    Ok(PyArray1::from_slice(py, &samples))
}

/// Loads a WAV file (PCM 8/16/24/32-bit or float32, channels averaged to mono) →
/// (float32 samples, sample_rate). With `sample_rate`, the samples are resampled to that rate.
#[pyfunction]
#[pyo3(signature = (path, sample_rate=None))]
fn load_wav<'py>(
    py: Python<'py>,
    path: std::path::PathBuf,
    sample_rate: Option<i64>,
) -> PyResult<(Bound<'py, PyArray1<f32>>, u32)> {
    let target = sample_rate.map(|r| rate_hz("sample_rate", r)).transpose()?;
    let (samples, rate) = crate::pool::detach(py, || -> avsim::Result<(Vec<f32>, u32)> {
        let (samples, rate) = core_load_wav(&path)?;
        match target {
            Some(to) if to != rate => {
                avsim::audio::check_sample_rate(to)?;
                Ok((resample(&samples, rate, to), to))
            }
            _ => Ok((samples, rate)),
        }
    })
    .py()?;
    Ok((PyArray1::from_vec(py, samples), rate))
}

pub fn register(m: &Bound<'_, PyModule>) -> PyResult<()> {
    m.add_function(wrap_pyfunction!(spectrogram, m)?)?;
    m.add_function(wrap_pyfunction!(sound_names, m)?)?;
    m.add_function(wrap_pyfunction!(sound_info, m)?)?;
    m.add_function(wrap_pyfunction!(sound_samples, m)?)?;
    m.add_function(wrap_pyfunction!(load_wav, m)?)?;
    Ok(())
}
