//! Late reverberation: band-filtered noise shaped by the traced band energy envelope.
//!
//! One noise bank per (sample rate, length) is generated once per process and shared by every field,
//! receiver and heading: seeded white noise split into the octave bands by the masks of
//! [`super::bands`] (periodic, so offsets wrap without seams). A synthesis reads the bank at seeded
//! offsets — the right ear half a bank away from the left, so the ears' noise never overlaps and is
//! decorrelated — and multiplies it by per-band gains interpolated between late bin centres. No
//! filtering happens per synthesis: it costs `bands × samples` multiply-adds per ear.

use super::bands;
use crate::geometry::NUM_BANDS;
use parking_lot::Mutex;
use rand::{RngExt, SeedableRng};
use rand_chacha::ChaCha8Rng;
use realfft::num_complex::Complex;
use std::sync::{Arc, OnceLock};

/// Seed of the shared noise banks (fixed: the per-synthesis offsets carry the user's seed).
const BANK_SEED: u64 = 0xA5F1_E1D5_0000_0001;

/// Band-split white noise: `bands[b]` has the band's share of a unit-variance white noise, and the
/// bands sum to that white noise.
pub struct NoiseBank {
    /// Sample rate in Hz.
    pub sample_rate_hz: u32,
    /// Length in samples (a power of two).
    pub len: usize,
    /// `[band][sample]`.
    pub bands: Vec<Vec<f32>>,
}

impl NoiseBank {
    fn generate(sample_rate_hz: u32, len: usize) -> NoiseBank {
        let mut rng = ChaCha8Rng::seed_from_u64(BANK_SEED ^ sample_rate_hz as u64);
        // Uniform noise scaled to unit variance (√12 · (u − ½)).
        let mut white: Vec<f32> = (0..len).map(|_| (rng.random::<f32>() - 0.5) * 12f32.sqrt()).collect();
        let mut spectrum = vec![Complex::new(0.0f32, 0.0); len / 2 + 1];
        let ok = bands::forward(len).process(&mut white, &mut spectrum).is_ok();
        let inverse = bands::inverse(len);
        let bands = (0..NUM_BANDS)
            .map(|b| {
                let mut s: Vec<Complex<f32>> = spectrum
                    .iter()
                    .enumerate()
                    .map(|(k, &x)| {
                        x * (bands::band_weight(b, k as f32 * sample_rate_hz as f32 / len as f32) / len as f32)
                    })
                    .collect();
                s[0].im = 0.0;
                if let Some(last) = s.last_mut() {
                    last.im = 0.0;
                }
                let mut out = vec![0.0f32; len];
                if !ok || inverse.process(&mut s, &mut out).is_err() {
                    out.fill(0.0);
                }
                out
            })
            .collect();
        NoiseBank { sample_rate_hz, len, bands }
    }

    /// The shared bank for `sample_rate_hz` holding at least `2 · rir_samples` samples.
    pub fn shared(sample_rate_hz: u32, rir_samples: usize) -> Arc<NoiseBank> {
        static BANKS: OnceLock<Mutex<Vec<Arc<NoiseBank>>>> = OnceLock::new();
        let len = (2 * rir_samples).next_power_of_two().max(1 << 14);
        let banks = BANKS.get_or_init(|| Mutex::new(Vec::new()));
        let mut banks = banks.lock();
        if let Some(b) = banks.iter().find(|b| b.sample_rate_hz == sample_rate_hz && b.len >= len) {
            return b.clone();
        }
        let bank = Arc::new(NoiseBank::generate(sample_rate_hz, len));
        banks.retain(|b| b.sample_rate_hz != sample_rate_hz);
        banks.push(bank.clone());
        bank
    }
}

/// Adds late reverberation to `out` (one ear), samples `start..out.len()`.
///
/// `late` is `[bin][band]` energy (squared amplitude summed over the bin) for bins of `bin_s`
/// seconds starting at `start_s`; the gain of band `b` in bin `j` is `√(E[j][b] / samples per bin)`,
/// linearly interpolated between bin centres. `offset` is where this ear reads the bank.
pub fn add_late(out: &mut [f32], bank: &NoiseBank, late: &[f32], start_s: f32, bin_s: f32, offset: usize) {
    let sr = bank.sample_rate_hz as f32;
    let num_bins = late.len() / NUM_BANDS;
    if num_bins == 0 || out.is_empty() {
        return;
    }
    let per_bin = (bin_s * sr).max(1.0);
    let start = ((start_s * sr).round() as usize).min(out.len());
    let gain = |bin: usize, band: usize| (late[bin.min(num_bins - 1) * NUM_BANDS + band] / per_bin).max(0.0).sqrt();
    let mask = bank.len - 1;
    for band in 0..NUM_BANDS {
        let noise = &bank.bands[band];
        // Piecewise-linear gain between bin centres; constant before the first and after the last.
        let mut s = start;
        while s < out.len() {
            let pos = (s - start) as f32 / per_bin - 0.5; // in bins, relative to the first centre
            let j = pos.floor();
            let (g0, g1) = if j < 0.0 {
                (gain(0, band), gain(0, band))
            } else {
                (gain(j as usize, band), gain(j as usize + 1, band))
            };
            let seg_end = if j < 0.0 {
                start + (0.5 * per_bin).ceil() as usize
            } else {
                start + ((j + 1.5) * per_bin).ceil() as usize
            }
            .clamp(s + 1, out.len());
            let (j0, slope) = if j < 0.0 { (0.0, 0.0) } else { (j, (g1 - g0) / per_bin) };
            let base = g0 - slope * ((j0 + 0.5) * per_bin);
            for (i, o) in out[s..seg_end].iter_mut().enumerate() {
                let t = (s + i - start) as f32;
                let g = base + slope * t;
                *o += g * noise[(offset + s + i) & mask];
            }
            s = seg_end;
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn bank_bands_sum_to_unit_white_noise() {
        let bank = NoiseBank::shared(16_000, 10_000);
        let n = bank.len;
        let total: f64 = (0..n).map(|i| bank.bands.iter().map(|b| b[i]).sum::<f32>() as f64).map(|x| x * x).sum();
        let var = total / n as f64;
        assert!((var - 1.0).abs() < 0.02, "variance {var}");
    }

    #[test]
    fn constant_envelope_gives_the_requested_energy() {
        let bank = NoiseBank::shared(16_000, 16_000);
        let bins = 50;
        let late = vec![0.01f32; bins * NUM_BANDS]; // 0.01 per 10 ms bin
        let mut out = vec![0.0f32; 16_000 / 100 * bins];
        add_late(&mut out, &bank, &late, 0.0, 0.01, 123);
        let energy: f32 = out.iter().map(|x| x * x).sum();
        let expected = 0.01 * bins as f32;
        assert!((energy / expected - 1.0).abs() < 0.05, "{energy} vs {expected}");
    }
}
