//! The octave filter bank used to turn per-band energies into signals: smooth spectral masks that
//! sum to exactly one at every frequency (a partition of unity), applied by FFT.
//!
//! Band `b` (centre `125·2^b` Hz) has weight `cos²(π/2 · (log2(f/125) − b))` within one octave of
//! its centre; the lowest band extends to DC and the highest to Nyquist. Neighbouring weights are
//! `cos²` and `sin²` of the same angle, so a signal whose bands all carry the same gain passes
//! unchanged.

use crate::geometry::{BAND_CENTERS_HZ, NUM_BANDS};
use realfft::num_complex::Complex;
use realfft::{ComplexToReal, RealFftPlanner, RealToComplex};
use std::cell::RefCell;
use std::sync::Arc;

/// Weight of band `band` at frequency `f_hz` (the weights of all bands sum to 1).
pub fn band_weight(band: usize, f_hz: f32) -> f32 {
    let x = (f_hz.max(1e-3) / BAND_CENTERS_HZ[0]).log2() - band as f32;
    if (band == 0 && x <= 0.0) || (band == NUM_BANDS - 1 && x >= 0.0) {
        return 1.0;
    }
    if x.abs() >= 1.0 {
        return 0.0;
    }
    let c = (std::f32::consts::FRAC_PI_2 * x).cos();
    c * c
}

/// Band masks for an FFT of `n` points at `sample_rate_hz`: `[band][bin]`, `n/2 + 1` bins each.
pub fn band_masks(n: usize, sample_rate_hz: u32) -> Vec<Vec<f32>> {
    let bins = n / 2 + 1;
    (0..NUM_BANDS)
        .map(|b| (0..bins).map(|k| band_weight(b, k as f32 * sample_rate_hz as f32 / n as f32)).collect())
        .collect()
}

/// Cached masks per (FFT size, sample rate).
type MaskCache = Vec<((usize, u32), Arc<Vec<Vec<f32>>>)>;

thread_local! {
    static PLANNER: RefCell<RealFftPlanner<f32>> = RefCell::new(RealFftPlanner::new());
    static MASKS: RefCell<MaskCache> = const { RefCell::new(Vec::new()) };
}

/// [`band_masks`], cached per thread for the last few (size, sample rate) pairs.
pub fn shared_masks(n: usize, sample_rate_hz: u32) -> Arc<Vec<Vec<f32>>> {
    MASKS.with(|m| {
        let mut m = m.borrow_mut();
        if let Some((_, masks)) = m.iter().find(|(k, _)| *k == (n, sample_rate_hz)) {
            return masks.clone();
        }
        let masks = Arc::new(band_masks(n, sample_rate_hz));
        if m.len() >= 8 {
            m.remove(0);
        }
        m.push(((n, sample_rate_hz), masks.clone()));
        masks
    })
}

/// A forward real FFT plan of size `n` (plans are cached per thread).
pub fn forward(n: usize) -> Arc<dyn RealToComplex<f32>> {
    PLANNER.with(|p| p.borrow_mut().plan_fft_forward(n))
}

/// An inverse real FFT plan of size `n` (unnormalised: divide by `n`).
pub fn inverse(n: usize) -> Arc<dyn ComplexToReal<f32>> {
    PLANNER.with(|p| p.borrow_mut().plan_fft_inverse(n))
}

/// Filters `signal` to one octave band (same masks as synthesis), by zero-padded FFT.
/// For analysis (RT60 per band, band energies); output has the input's length.
pub fn band_filter(signal: &[f32], sample_rate_hz: u32, band: usize) -> Vec<f32> {
    let n = (2 * signal.len()).next_power_of_two().max(64);
    let mut input = vec![0.0f32; n];
    input[..signal.len()].copy_from_slice(signal);
    let mut spectrum = vec![Complex::new(0.0f32, 0.0); n / 2 + 1];
    if forward(n).process(&mut input, &mut spectrum).is_err() {
        return vec![0.0; signal.len()];
    }
    for (k, s) in spectrum.iter_mut().enumerate() {
        *s *= band_weight(band.min(NUM_BANDS - 1), k as f32 * sample_rate_hz as f32 / n as f32) / n as f32;
    }
    spectrum[0].im = 0.0;
    if let Some(last) = spectrum.last_mut() {
        last.im = 0.0;
    }
    let mut out = vec![0.0f32; n];
    if inverse(n).process(&mut spectrum, &mut out).is_err() {
        return vec![0.0; signal.len()];
    }
    out.truncate(signal.len());
    out
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn band_weights_partition_unity() {
        for i in 0..500 {
            let f = 10.0 * 1.02f32.powi(i);
            let s: f32 = (0..NUM_BANDS).map(|b| band_weight(b, f)).sum();
            assert!((s - 1.0).abs() < 1e-5, "{f} Hz: {s}");
        }
        assert_eq!(band_weight(3, 1000.0), 1.0);
        assert!(band_weight(3, 500.0) < 1e-6 && band_weight(3, 2000.0) < 1e-6);
    }
}
