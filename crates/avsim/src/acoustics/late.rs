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

    /// The shared bank for `sample_rate_hz` and `2 · rir_samples` samples (rounded up to a power
    /// of two). Exactly one bank per (rate, length) and never replaced: a synthesis must not depend
    /// on which longer responses other threads happened to synthesise first (that made
    /// observations differ from run to run).
    pub fn shared(sample_rate_hz: u32, rir_samples: usize) -> Arc<NoiseBank> {
        static BANKS: OnceLock<Mutex<Vec<Arc<NoiseBank>>>> = OnceLock::new();
        let len = (2 * rir_samples).next_power_of_two().max(1 << 14);
        let banks = BANKS.get_or_init(|| Mutex::new(Vec::new()));
        let mut banks = banks.lock();
        if let Some(b) = banks.iter().find(|b| b.sample_rate_hz == sample_rate_hz && b.len == len) {
            return b.clone();
        }
        let bank = Arc::new(NoiseBank::generate(sample_rate_hz, len));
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
    let total = out.len();
    let per_bin = (bin_s * sr).max(1.0);
    let start = ((start_s * sr).round() as usize).min(total);
    let gain = |bin: usize, band: usize| (late[bin.min(num_bins - 1) * NUM_BANDS + band] / per_bin).max(0.0).sqrt();
    // Segment k holds the samples between the centres of bins k−1 and k (k = 0: before the first
    // centre, k = num_bins: after the last), where the gain is linear.
    let boundary = |k: usize| (start + ((k as f32 - 0.5) * per_bin).max(0.0).ceil() as usize).min(total);
    for k in 0..=num_bins {
        let s0 = if k == 0 { start } else { boundary(k) };
        let s1 = if k == num_bins { total } else { boundary(k + 1) };
        if s0 >= s1 {
            continue;
        }
        for band in 0..NUM_BANDS {
            let (ga, gb) = (gain(k.saturating_sub(1), band), gain(k, band));
            let (g0, slope) = if k == 0 || k == num_bins {
                (if k == 0 { gb } else { ga }, 0.0)
            } else {
                let p0 = (s0 - start) as f32 / per_bin - 0.5 - (k - 1) as f32;
                (ga + (gb - ga) * p0, (gb - ga) / per_bin)
            };
            if g0 == 0.0 && slope == 0.0 {
                continue;
            }
            mac_wrapped(&mut out[s0..s1], &bank.bands[band], (offset + s0) & (bank.len - 1), g0, slope);
        }
    }
}

/// `out[i] += (g0 + slope·i) · noise[(at + i) mod len]`, split into contiguous runs so it vectorises.
fn mac_wrapped(out: &mut [f32], noise: &[f32], at: usize, g0: f32, slope: f32) {
    let first = (noise.len() - at).min(out.len());
    let (a, b) = out.split_at_mut(first);
    mac(a, &noise[at..at + first], g0, slope);
    let mut done = first;
    for chunk in b.chunks_mut(noise.len()) {
        let n = chunk.len();
        mac(chunk, &noise[..n], g0 + slope * done as f32, slope);
        done += n;
    }
}

fn mac(out: &mut [f32], noise: &[f32], g0: f32, slope: f32) {
    // Eight lanes with their own ramp offsets, so the loop vectorises without int→float conversions.
    const RAMP: [f32; 8] = [0.0, 1.0, 2.0, 3.0, 4.0, 5.0, 6.0, 7.0];
    let n = out.len().min(noise.len());
    let (out, noise) = (&mut out[..n], &noise[..n]);
    let mut base = g0;
    let mut o8 = out.chunks_exact_mut(8);
    let mut x8 = noise.chunks_exact(8);
    for (o, x) in (&mut o8).zip(&mut x8) {
        for j in 0..8 {
            o[j] += (base + slope * RAMP[j]) * x[j];
        }
        base += 8.0 * slope;
    }
    for (j, (o, x)) in o8.into_remainder().iter_mut().zip(x8.remainder()).enumerate() {
        *o += (base + slope * RAMP[j]) * x;
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn a_longer_bank_never_replaces_a_shorter_one() {
        // Regression: a request after a longer bank existed used to get the longer bank, so a
        // response's late reverberation depended on what other threads had synthesised before.
        let short = NoiseBank::shared(22_050, 10_000);
        let _long = NoiseBank::shared(22_050, 40_000);
        let again = NoiseBank::shared(22_050, 10_000);
        assert_eq!(again.len, short.len);
        assert!(Arc::ptr_eq(&short, &again));
    }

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
