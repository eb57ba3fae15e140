//! The SoundSpaces audio observation: per-channel log-magnitude spectrogram, 4×4 mean-pooled.
//!
//! Per channel: |STFT| with `n_fft` 512, hop 160, window length 400 (periodic Hann, zero-padded
//! and centred in the 512-sample frame), `center = True` with zero padding of `n_fft / 2` samples
//! at both ends (librosa 0.11's `stft` defaults, `pad_mode = "constant"`), then 4×4 mean pooling
//! with zero padding at the end (skimage `block_reduce(x, (4, 4), np.mean)`, `cval = 0`), then
//! `log1p`. Channels are stacked last: the output is `(65, T, 2)` row-major.
//!
//! Both channels share one complex FFT per frame: the frame `z = l·w + i·r·w` is transformed and
//! split by Hermitian symmetry, `L[k] = (Z[k] + conj Z[−k]) / 2`, `R[k] = (Z[k] − conj Z[−k]) / 2i`.
//! A 512-point complex FFT is cheaper than two 512-point real FFTs (each a 256-point complex FFT
//! plus a post-processing pass that cost as much as the FFT itself here). The split's rounding
//! error follows the louder channel: a few 1e-7 of the largest output value against two real
//! FFTs (the unit tests), far below the 1e-4 the librosa comparison allows.

use super::sample_rate::check_sample_rate;
use crate::{Error, Result};
use ln_1p::ln_1p_in_place;
use rustfft::num_complex::Complex;
use rustfft::{Fft, FftPlanner};
use std::sync::Arc;

mod ln_1p;

/// FFT size of each STFT frame, samples.
pub const N_FFT: usize = 512;
/// Hop between STFT frames, samples.
pub const HOP_LENGTH: usize = 160;
/// Length of the Hann window inside each frame, samples.
pub const WIN_LENGTH: usize = 400;
/// Side of the square mean-pooling block (frequency bins × frames).
pub const POOL: usize = 4;
/// Number of STFT frequency bins (`N_FFT / 2 + 1`).
pub const NUM_BINS: usize = N_FFT / 2 + 1;
/// Number of pooled frequency rows (`ceil(NUM_BINS / POOL)` = 65).
pub const NUM_ROWS: usize = NUM_BINS.div_ceil(POOL);

/// Offset of the window's first tap inside a frame, samples (56).
const WIN_OFFSET: usize = (N_FFT - WIN_LENGTH) / 2;
/// Frequency bins rounded up to whole pooling blocks (260). The bins past [`NUM_BINS`] are never
/// written, so they stay zero and every block sums exactly `POOL` values, as skimage's `cval = 0`
/// padding does.
const PADDED_BINS: usize = NUM_ROWS * POOL;

/// Periodic Hann window of `len` samples (`scipy.signal.get_window("hann", len, fftbins=True)`):
/// `w[n] = 0.5 − 0.5·cos(2πn / len)`.
pub fn hann_periodic(len: usize) -> Vec<f32> {
    (0..len).map(|n| (0.5 - 0.5 * (2.0 * std::f64::consts::PI * n as f64 / len as f64).cos()) as f32).collect()
}

/// Number of STFT frames for `num_samples` samples with `center = True` (`1 + num_samples / 160`).
pub fn num_frames(num_samples: usize) -> usize {
    1 + num_samples / HOP_LENGTH
}

/// Output shape `(65, T, 2)` of the spectrogram of `num_samples` samples per channel: pooled
/// frequency rows, pooled frames (`T = ceil(num_frames / 4)`), channels. T = 26 for 1 s at
/// 16 kHz, 69 for 1 s at 44.1 kHz. The one place this shape is derived.
pub fn output_shape(num_samples: usize) -> (usize, usize, usize) {
    (NUM_ROWS, num_frames(num_samples).div_ceil(POOL), 2)
}

/// A planned spectrogram for a fixed sample rate and number of samples per channel.
///
/// Plans the 512-point complex FFT once and holds all scratch buffers, so [`Spectrogram::compute`]
/// does not allocate.
#[derive(Clone)]
pub struct Spectrogram {
    sample_rate_hz: u32,
    num_samples: usize,
    num_frames: usize,
    num_cols: usize,
    /// The 400-sample periodic Hann window (it sits at offset 56 of each 512-sample frame).
    window: Vec<f32>,
    fft: Arc<dyn Fft<f32>>,
    /// One frame of both channels, `left·w + i·right·w`; the FFT overwrites it with its spectrum.
    frame: Vec<Complex<f32>>,
    scratch: Vec<Complex<f32>>,
}

impl std::fmt::Debug for Spectrogram {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.debug_struct("Spectrogram")
            .field("sample_rate_hz", &self.sample_rate_hz)
            .field("num_samples", &self.num_samples)
            .field("shape", &self.shape())
            .finish()
    }
}

impl Spectrogram {
    /// Plans a spectrogram of `num_samples` samples per channel at `sample_rate_hz` Hz
    /// (8 kHz – 192 kHz). The sample rate does not change the computation (the STFT parameters are
    /// fixed in samples), it is kept to validate and describe inputs.
    pub fn new(sample_rate_hz: u32, num_samples: usize) -> Result<Spectrogram> {
        check_sample_rate(sample_rate_hz)?;
        if num_samples == 0 {
            return Err(Error::invalid("num_samples", num_samples, "a spectrogram needs at least one sample"));
        }
        let num_frames = num_frames(num_samples);
        let (_, num_cols, _) = output_shape(num_samples);
        let fft = FftPlanner::<f32>::new().plan_fft_forward(N_FFT);
        Ok(Spectrogram {
            sample_rate_hz,
            num_samples,
            num_frames,
            num_cols,
            window: hann_periodic(WIN_LENGTH),
            frame: vec![Complex::new(0.0, 0.0); N_FFT],
            scratch: vec![Complex::new(0.0, 0.0); fft.get_inplace_scratch_len()],
            fft,
        })
    }

    /// Output shape `(65, T, 2)`: pooled frequency rows, pooled frames, channels.
    /// T = 26 for 1 s at 16 kHz, 69 for 1 s at 44.1 kHz.
    pub fn shape(&self) -> (usize, usize, usize) {
        (NUM_ROWS, self.num_cols, 2)
    }

    /// Number of output values (`65 · T · 2`).
    pub fn len(&self) -> usize {
        NUM_ROWS * self.num_cols * 2
    }

    /// Always false: a spectrogram has at least one frame.
    pub fn is_empty(&self) -> bool {
        false
    }

    /// Sample rate given at construction, Hz.
    pub fn sample_rate_hz(&self) -> u32 {
        self.sample_rate_hz
    }

    /// Samples per channel expected by [`Spectrogram::compute`].
    pub fn num_samples(&self) -> usize {
        self.num_samples
    }

    /// Computes the spectrogram of the binaural signal (`left`, `right`), each
    /// [`Spectrogram::num_samples`] long, into `out` (length [`Spectrogram::len`], layout
    /// `(65, T, 2)` row-major).
    pub fn compute(&mut self, left: &[f32], right: &[f32], out: &mut [f32]) -> Result<()> {
        for (name, len) in [("left", left.len()), ("right", right.len())] {
            if len != self.num_samples {
                return Err(Error::invalid(name, len, format!("expected {} samples per channel", self.num_samples)));
            }
        }
        if out.len() != self.len() {
            return Err(Error::invalid("out", out.len(), format!("expected {} values (65·T·2)", self.len())));
        }
        // Twice the magnitudes of both channels, summed over the frames of the current output
        // column. On the stack: 2 KiB, and `compute` stays allocation-free.
        let mut sums = [[0.0f32; PADDED_BINS]; 2];
        for t in 0..self.num_frames {
            self.fill_frame(t, left, right);
            self.fft.process_with_scratch(&mut self.frame, &mut self.scratch);
            add_magnitudes(&self.frame, &mut sums);
            if t % POOL == POOL - 1 || t + 1 == self.num_frames {
                write_column(&sums, t / POOL, self.num_cols, out);
                sums = [[0.0; PADDED_BINS]; 2];
            }
        }
        Ok(())
    }

    /// Packs frame `t` of both channels into `self.frame`, writing every element once.
    fn fill_frame(&mut self, t: usize, left: &[f32], right: &[f32]) {
        // Frame t covers padded samples [t·hop, t·hop + n_fft), i.e. original samples from
        // t·hop − n_fft/2; only the window's 400 taps can be non-zero. Taps [lo, hi) of the window
        // fall inside the signal; the rest (at the edges) read the `center = True` zero padding.
        let start = (t * HOP_LENGTH) as isize - (N_FFT / 2 - WIN_OFFSET) as isize;
        let len = self.num_samples as isize;
        let lo = (-start).clamp(0, WIN_LENGTH as isize) as usize;
        let hi = ((len - start).clamp(0, WIN_LENGTH as isize) as usize).max(lo);
        // The FFT runs in place, so the zeros around the taps must be rewritten every frame.
        let (head, rest) = self.frame.split_at_mut(WIN_OFFSET + lo);
        let (taps, tail) = rest.split_at_mut(hi - lo);
        head.fill(Complex::new(0.0, 0.0));
        tail.fill(Complex::new(0.0, 0.0));
        let first = (start + lo as isize) as usize;
        let samples = first..first + (hi - lo);
        for (((z, &l), &r), &w) in
            taps.iter_mut().zip(&left[samples.clone()]).zip(&right[samples]).zip(&self.window[lo..hi])
        {
            *z = Complex::new(l * w, r * w);
        }
    }
}

/// Adds `2·|L[k]|` and `2·|R[k]|`, k in 0..=256, of the packed spectrum `z` to `sums`.
///
/// With `a = Z[k]` and `b = Z[512 − k]`: `2·L[k] = a + conj b` and `2·R[k] = −i·(a − conj b)`,
/// whose magnitudes need no division (the factor 2 is folded into the pooling mean).
fn add_magnitudes(z: &[Complex<f32>], sums: &mut [[f32; PADDED_BINS]; 2]) {
    let [left, right] = sums;
    // Z[0] is its own mirror: 2·L[0] = 2·Re Z[0], 2·R[0] = 2·Im Z[0].
    left[0] += 2.0 * z[0].re.abs();
    right[0] += 2.0 * z[0].im.abs();
    // Z[511], Z[510], …, Z[256]: the mirrors of bins 1..=256 as one reversed slice, so the loop
    // has no index arithmetic or branch and vectorises.
    let mirrors = z[N_FFT / 2..].iter().rev();
    for (((a, b), l), r) in z[1..NUM_BINS].iter().zip(mirrors).zip(&mut left[1..NUM_BINS]).zip(&mut right[1..NUM_BINS])
    {
        let (sum_re, sum_im) = (a.re + b.re, a.im - b.im);
        let (diff_re, diff_im) = (a.re - b.re, a.im + b.im);
        // sqrt(re² + im²) rather than `hypot`, which is several times slower.
        *l += (sum_re * sum_re + sum_im * sum_im).sqrt();
        *r += (diff_re * diff_re + diff_im * diff_im).sqrt();
    }
}

/// Writes output column `col` (`log1p` of the 4×4 block means) from the summed doubled magnitudes.
fn write_column(sums: &[[f32; PADDED_BINS]; 2], col: usize, num_cols: usize, out: &mut [f32]) {
    // A block mean divides by 16 even where the last column has fewer than 4 frames (skimage's
    // zero padding); the extra 2 undoes the doubled magnitudes. A power of two: exact.
    let scale = 1.0 / (2 * POOL * POOL) as f32;
    let [left, right] = sums;
    let mut means = [0.0f32; 2 * NUM_ROWS];
    for ((m, l), r) in means.chunks_exact_mut(2).zip(left.chunks_exact(POOL)).zip(right.chunks_exact(POOL)) {
        m[0] = l.iter().sum::<f32>() * scale;
        m[1] = r.iter().sum::<f32>() * scale;
    }
    ln_1p_in_place(&mut means);
    for (row, m) in means.chunks_exact(2).enumerate() {
        let i = (row * num_cols + col) * 2;
        out[i..i + 2].copy_from_slice(m);
    }
}

/// Convenience: the `(65, T, 2)` spectrogram of (`left`, `right`) at `sample_rate_hz`, with its shape.
pub fn spectrogram(left: &[f32], right: &[f32], sample_rate_hz: u32) -> Result<(Vec<f32>, (usize, usize, usize))> {
    if left.len() != right.len() {
        return Err(Error::invalid(
            "right",
            right.len(),
            format!("channels differ in length (left has {})", left.len()),
        ));
    }
    let mut spec = Spectrogram::new(sample_rate_hz, left.len())?;
    let mut out = vec![0.0; spec.len()];
    spec.compute(left, right, &mut out)?;
    Ok((out, spec.shape()))
}

#[cfg(test)]
mod tests {
    use super::*;
    use rand::{RngExt, SeedableRng};
    use rand_chacha::ChaCha8Rng;
    use realfft::RealFftPlanner;

    /// The straightforward spectrogram the packed one must reproduce: per channel, one 512-point
    /// real FFT per frame of the zero-padded windowed frame, per-frame block sums, then the mean
    /// and `log1p`.
    fn reference(left: &[f32], right: &[f32]) -> Vec<f32> {
        let (rows, cols, _) = output_shape(left.len());
        let window = hann_periodic(WIN_LENGTH);
        let fft = RealFftPlanner::<f32>::new().plan_fft_forward(N_FFT);
        let mut out = vec![0.0; rows * cols * 2];
        for (channel, signal) in [left, right].into_iter().enumerate() {
            let mut pooled = vec![0.0f32; rows * cols];
            for t in 0..num_frames(signal.len()) {
                let mut frame = vec![0.0f32; N_FFT];
                for (n, x) in frame.iter_mut().enumerate().skip(WIN_OFFSET).take(WIN_LENGTH) {
                    let i = (t * HOP_LENGTH + n) as isize - (N_FFT / 2) as isize;
                    if (0..signal.len() as isize).contains(&i) {
                        *x = signal[i as usize] * window[n - WIN_OFFSET];
                    }
                }
                let mut spectrum = fft.make_output_vec();
                fft.process(&mut frame, &mut spectrum).unwrap();
                for (row, block) in spectrum.chunks(POOL).enumerate() {
                    let sum: f32 = block.iter().map(|c| (c.re * c.re + c.im * c.im).sqrt()).sum();
                    pooled[row * cols + t / POOL] += sum;
                }
            }
            for (i, &sum) in pooled.iter().enumerate() {
                out[i * 2 + channel] = (sum / (POOL * POOL) as f32).ln_1p();
            }
        }
        out
    }

    /// Largest |packed − reference| over the output, relative to the reference's largest value.
    fn relative_deviation(left: &[f32], right: &[f32]) -> f32 {
        let (ours, _) = spectrogram(left, right, 16_000).unwrap();
        let expected = reference(left, right);
        assert_eq!(ours.len(), expected.len());
        let max = expected.iter().fold(0.0f32, |m, &x| m.max(x.abs()));
        let dev = ours.iter().zip(&expected).fold(0.0f32, |m, (&a, &b)| m.max((a - b).abs()));
        if max == 0.0 {
            dev
        } else {
            dev / max
        }
    }

    fn noise(len: usize, seed: u64) -> Vec<f32> {
        let mut rng = ChaCha8Rng::seed_from_u64(seed);
        (0..len).map(|_| rng.random::<f32>() * 2.0 - 1.0).collect()
    }

    fn impulse(len: usize, at: usize) -> Vec<f32> {
        let mut x = vec![0.0; len];
        x[at] = 1.0;
        x
    }

    #[test]
    fn packed_matches_two_real_ffts_on_noise() {
        let mut worst = 0.0f32;
        // One second at 16 kHz and 44.1 kHz, plus lengths whose last frame or pooling column is
        // partial, and signals shorter than one window.
        for (i, &len) in [16_000, 44_100, 16_001, 16_159, 16_160, 639, 400, 161, 1].iter().enumerate() {
            let (left, right) = (noise(len, 2 * i as u64), noise(len, 2 * i as u64 + 1));
            let dev = relative_deviation(&left, &right);
            assert!(dev < 1e-5, "len {len}: relative deviation {dev:e}");
            worst = worst.max(dev);
            // A channel 80 dB below the other: the packed split's error follows the louder one.
            let quiet: Vec<f32> = right.iter().map(|x| x * 1e-4).collect();
            let dev = relative_deviation(&left, &quiet);
            assert!(dev < 1e-5, "len {len}, quiet right: relative deviation {dev:e}");
            worst = worst.max(dev);
        }
        eprintln!("packed vs two real FFTs, noise: max relative deviation {worst:e}");
    }

    #[test]
    fn packed_matches_two_real_ffts_at_the_edges() {
        let mut worst = 0.0f32;
        for len in [16_000, 44_100, 16_001, 401] {
            let silence = vec![0.0; len];
            let cases = [
                (impulse(len, 0), silence.clone()),
                (silence.clone(), impulse(len, 0)),
                (impulse(len, len - 1), silence.clone()),
                (silence.clone(), impulse(len, len - 1)),
                (impulse(len, 0), impulse(len, len - 1)),
                (impulse(len, len - 1), impulse(len, 0)),
                (impulse(len, 1), noise(len, 9)),
            ];
            for (case, (left, right)) in cases.iter().enumerate() {
                let dev = relative_deviation(left, right);
                assert!(dev < 1e-5, "len {len}, case {case}: relative deviation {dev:e}");
                worst = worst.max(dev);
            }
            let (zeros, _) = spectrogram(&silence, &silence, 16_000).unwrap();
            assert!(zeros.iter().all(|&x| x == 0.0), "silence must give exact zeros");
        }
        eprintln!("packed vs two real FFTs, edges: max relative deviation {worst:e}");
    }

    #[test]
    fn compute_reuses_its_buffers() {
        // A second call on the same plan must not see the first call's frame or sums.
        let len = 16_000;
        let mut spec = Spectrogram::new(16_000, len).unwrap();
        let mut out = vec![0.0; spec.len()];
        spec.compute(&noise(len, 20), &noise(len, 21), &mut out).unwrap();
        let (left, right) = (impulse(len, len - 1), impulse(len, 0));
        spec.compute(&left, &right, &mut out).unwrap();
        let expected = reference(&left, &right);
        let dev = out.iter().zip(&expected).fold(0.0f32, |m, (&a, &b)| m.max((a - b).abs()));
        assert!(dev < 1e-6, "deviation {dev:e}");
    }

    #[test]
    fn window_is_periodic_hann() {
        let w = hann_periodic(400);
        assert_eq!(w[0], 0.0);
        assert!((w[200] - 1.0).abs() < 1e-7);
        // Periodic: w[n] = w[400 − n] and the last tap is not zero.
        for n in 1..400 {
            assert!((w[n] - w[400 - n]).abs() < 1e-6, "n = {n}");
        }
        assert!(w[399] > 0.0);
    }

    #[test]
    fn shapes_match_soundspaces() {
        assert_eq!(Spectrogram::new(16_000, 16_000).unwrap().shape(), (65, 26, 2));
        assert_eq!(Spectrogram::new(44_100, 44_100).unwrap().shape(), (65, 69, 2));
        assert_eq!(num_frames(16_000), 101);
        assert_eq!(num_frames(44_100), 276);
    }
}
