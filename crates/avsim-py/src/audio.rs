//! Python surface of `avsim::audio`: spectrogram, the sound bank, WAV loading, and hidden hooks
//! for tests and benchmarks of the per-step convolution.

use crate::errors::IntoPyResult;
use avsim::audio::convolve::{SegmentKey, SourceSpectrum, StepConvolver};
use avsim::audio::sound_bank::Split;
use avsim::audio::{load_wav as core_load_wav, resample, SoundBank, Spectrogram};
use numpy::{PyArray1, PyArray2, PyArray3, PyArrayMethods, PyReadonlyArray1, PyReadonlyArray2, PyUntypedArrayMethods};
use pyo3::exceptions::PyValueError;
use pyo3::prelude::*;
use pyo3::types::PyDict;
use std::collections::HashMap;

/// A 1-D or 2-D float array from Python, float32 or float64.
#[derive(FromPyObject)]
enum Floats2<'py> {
    F32(PyReadonlyArray2<'py, f32>),
    F64(PyReadonlyArray2<'py, f64>),
}

#[derive(FromPyObject)]
enum Floats1<'py> {
    F32(PyReadonlyArray1<'py, f32>),
    F64(PyReadonlyArray1<'py, f64>),
}

/// Copies a (2, N) array into two channel vectors, checking the shape.
fn two_channels(name: &str, array: &Floats2<'_>) -> PyResult<(Vec<f32>, Vec<f32>)> {
    let (shape, flat): (Vec<usize>, Vec<f32>) = match array {
        Floats2::F32(a) => (a.shape().to_vec(), a.as_array().iter().copied().collect()),
        Floats2::F64(a) => (a.shape().to_vec(), a.as_array().iter().map(|&v| v as f32).collect()),
    };
    if shape.first() != Some(&2) || shape.get(1).is_none_or(|&n| n == 0) {
        return Err(PyValueError::new_err(format!("invalid {name} shape = {shape:?}: expected (2, N) with N ≥ 1")));
    }
    let n = shape[1];
    let right = flat[n..].to_vec();
    let mut left = flat;
    left.truncate(n);
    Ok((left, right))
}

fn mono(array: &Floats1<'_>) -> Vec<f32> {
    match array {
        Floats1::F32(a) => a.as_array().iter().copied().collect(),
        Floats1::F64(a) => a.as_array().iter().map(|&v| v as f32).collect(),
    }
}

fn rate_u32(name: &'static str, value: i64) -> PyResult<u32> {
    u32::try_from(value)
        .map_err(|_| PyValueError::new_err(format!("invalid {name} = {value}: must be a positive rate in Hz")))
}

/// The SoundSpaces spectrogram of a binaural waveform: `waveform` (2, N) float32 (or float64) at
/// `sample_rate` Hz → (65, T, 2) float32: |STFT| (n_fft 512, hop 160, Hann window 400, centred),
/// 4×4 mean pooling, log1p. T = 26 for 1 s at 16 kHz, 69 at 44.1 kHz.
#[pyfunction]
#[pyo3(signature = (waveform, sample_rate))]
fn spectrogram<'py>(py: Python<'py>, waveform: Floats2<'py>, sample_rate: i64) -> PyResult<Bound<'py, PyArray3<f32>>> {
    let rate = rate_u32("sample_rate", sample_rate)?;
    let (left, right) = two_channels("waveform", &waveform)?;
    let (out, shape) = py.detach(|| avsim::audio::spectrogram(&left, &right, rate)).py()?;
    PyArray1::from_vec(py, out).reshape([shape.0, shape.1, shape.2])
}

/// Names of the built-in sounds, all or those of `split` ("train", "val" or "test").
#[pyfunction]
#[pyo3(signature = (split=None))]
fn sound_names(split: Option<&str>) -> PyResult<Vec<String>> {
    let bank = SoundBank::builtin();
    let names = match split {
        None => bank.names(),
        Some(s) => bank.split(Split::parse(s).py()?),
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
    let rate = rate_u32("sample_rate", sample_rate)?;
    let samples = py.detach(|| SoundBank::builtin().samples(name, rate)).py()?;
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
    let target = sample_rate.map(|r| rate_u32("sample_rate", r)).transpose()?;
    let (samples, rate) = py
        .detach(|| -> avsim::Result<(Vec<f32>, u32)> {
            let (samples, rate) = core_load_wav(&path)?;
            match target {
                Some(to) if to != rate => {
                    avsim::audio::spectrogram::check_sample_rate(to)?;
                    Ok((resample(&samples, rate, to), to))
                }
                _ => Ok((samples, rate)),
            }
        })
        .py()?;
    Ok((PyArray1::from_vec(py, samples), rate))
}

/// Test hook: second `t` heard through `rir` (2, L) of the looped `sound_samples` → (2, sample_rate).
#[pyfunction]
fn _step_audio<'py>(
    py: Python<'py>,
    sound_samples: Floats1<'py>,
    rir: Floats2<'py>,
    t: u64,
    sample_rate: i64,
) -> PyResult<Bound<'py, PyArray2<f32>>> {
    let rate = rate_u32("sample_rate", sample_rate)?;
    let sound = mono(&sound_samples);
    let (left, right) = two_channels("rir", &rir)?;
    let out = py
        .detach(|| -> avsim::Result<Vec<f32>> {
            let mut conv = StepConvolver::new(rate, left.len())?;
            let n = rate as usize;
            let mut out = vec![0.0; 2 * n];
            let (l, r) = out.split_at_mut(n);
            conv.step(&sound, &left, &right, t, l, r)?;
            Ok(out)
        })
        .py()?;
    PyArray1::from_vec(py, out).reshape([2, rate as usize])
}

/// Benchmark hook: runs `num_steps` steps t = 0 … num_steps−1 as an env does (RIR spectrum once,
/// source spectra cached by segment, convolution + spectrogram per step) → the last spectrogram.
#[pyfunction]
fn _step_audio_loop<'py>(
    py: Python<'py>,
    sound_samples: Floats1<'py>,
    rir: Floats2<'py>,
    num_steps: u64,
    sample_rate: i64,
) -> PyResult<Bound<'py, PyArray3<f32>>> {
    let rate = rate_u32("sample_rate", sample_rate)?;
    let sound = mono(&sound_samples);
    let (left, right) = two_channels("rir", &rir)?;
    let (out, shape) = py
        .detach(|| -> avsim::Result<(Vec<f32>, (usize, usize, usize))> {
            let n = rate as usize;
            let mut conv = StepConvolver::new(rate, left.len())?;
            let mut spec = Spectrogram::new(rate, n)?;
            let rir = conv.rir_spectrum(&left, &right)?;
            let mut cache: HashMap<SegmentKey, SourceSpectrum> = HashMap::new();
            let (mut l, mut r) = (vec![0.0; n], vec![0.0; n]);
            let mut out = vec![0.0; spec.len()];
            for t in 0..num_steps {
                let key = conv.segment_key(sound.len(), t);
                if !cache.contains_key(&key) {
                    let src = conv.source_spectrum(&sound, t)?;
                    cache.insert(key, src);
                }
                if let Some(src) = cache.get(&key) {
                    conv.render(src, &rir, &mut l, &mut r)?;
                }
                spec.compute(&l, &r, &mut out)?;
            }
            Ok((out, spec.shape()))
        })
        .py()?;
    PyArray1::from_vec(py, out).reshape([shape.0, shape.1, shape.2])
}

pub fn register(m: &Bound<'_, PyModule>) -> PyResult<()> {
    m.add_function(wrap_pyfunction!(spectrogram, m)?)?;
    m.add_function(wrap_pyfunction!(sound_names, m)?)?;
    m.add_function(wrap_pyfunction!(sound_info, m)?)?;
    m.add_function(wrap_pyfunction!(sound_samples, m)?)?;
    m.add_function(wrap_pyfunction!(load_wav, m)?)?;
    // Hidden hooks: reachable as `avsim._native._step_audio…`, not re-exported by `avsim`.
    for hidden in [wrap_pyfunction!(_step_audio, m)?, wrap_pyfunction!(_step_audio_loop, m)?] {
        let name = hidden.getattr("__name__")?;
        m.add_function(hidden)?;
        m.getattr("__all__")?.call_method1("remove", (name,))?;
    }
    Ok(())
}
