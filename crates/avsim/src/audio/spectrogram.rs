//! The SoundSpaces audio observation: per-channel log-magnitude spectrogram, 4×4 mean-pooled.
//!
//! Per channel: |STFT| with `n_fft` 512, hop 160, window length 400 (periodic Hann, zero-padded
//! and centred in the 512-sample frame), `center = True` with zero padding of `n_fft / 2` samples
//! at both ends (librosa 0.11's `stft` defaults, `pad_mode = "constant"`), then 4×4 mean pooling
//! with zero padding at the end (skimage `block_reduce(x, (4, 4), np.mean)`, `cval = 0`), then
//! `log1p`. Channels are stacked last: the output is `(65, T, 2)` row-major.

use crate::{Error, Result};
use realfft::num_complex::Complex;
use realfft::{RealFftPlanner, RealToComplex};
use std::sync::Arc;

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

/// Lowest sample rate accepted anywhere in avsim (audio, acoustics, the task), Hz.
pub const MIN_SAMPLE_RATE_HZ: u32 = 8_000;
/// Highest sample rate accepted anywhere in avsim, Hz.
pub const MAX_SAMPLE_RATE_HZ: u32 = 192_000;

/// Checks that `sample_rate_hz` lies in [`MIN_SAMPLE_RATE_HZ`, `MAX_SAMPLE_RATE_HZ`]; the error
/// names the value `sample_rate`.
pub fn check_sample_rate(sample_rate_hz: u32) -> Result<()> {
    check_sample_rate_named("sample_rate", sample_rate_hz)
}

/// The one sample-rate range check of avsim: [`check_sample_rate`] with the error naming the
/// value `name` (a config key, an argument).
pub fn check_sample_rate_named(name: &'static str, sample_rate_hz: u32) -> Result<()> {
    if (MIN_SAMPLE_RATE_HZ..=MAX_SAMPLE_RATE_HZ).contains(&sample_rate_hz) {
        Ok(())
    } else {
        Err(Error::invalid(
            name,
            sample_rate_hz,
            format!("must lie in [{MIN_SAMPLE_RATE_HZ}, {MAX_SAMPLE_RATE_HZ}] Hz"),
        ))
    }
}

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
/// Plans the 512-point real FFT once and holds all scratch buffers, so [`Spectrogram::compute`]
/// does not allocate.
#[derive(Clone)]
pub struct Spectrogram {
    sample_rate_hz: u32,
    num_samples: usize,
    num_frames: usize,
    num_cols: usize,
    /// The 400-sample periodic Hann window (it sits at offset 56 of each 512-sample frame).
    window: Vec<f32>,
    fft: Arc<dyn RealToComplex<f32>>,
    frame: Vec<f32>,
    spectrum: Vec<Complex<f32>>,
    scratch: Vec<Complex<f32>>,
    /// Pooled sums of one channel, `NUM_ROWS × num_cols`.
    pooled: Vec<f32>,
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
        let fft = RealFftPlanner::<f32>::new().plan_fft_forward(N_FFT);
        Ok(Spectrogram {
            sample_rate_hz,
            num_samples,
            num_frames,
            num_cols,
            window: hann_periodic(WIN_LENGTH),
            frame: fft.make_input_vec(),
            spectrum: fft.make_output_vec(),
            scratch: fft.make_scratch_vec(),
            fft,
            pooled: vec![0.0; NUM_ROWS * num_cols],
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
        for (channel, signal) in [left, right].into_iter().enumerate() {
            self.pool_channel(signal)?;
            for (row, pooled_row) in self.pooled.chunks_exact(self.num_cols).enumerate() {
                let out_row = &mut out[row * self.num_cols * 2..(row + 1) * self.num_cols * 2];
                for (pair, &sum) in out_row.chunks_exact_mut(2).zip(pooled_row) {
                    pair[channel] = (sum / (POOL * POOL) as f32).ln_1p();
                }
            }
        }
        Ok(())
    }

    /// STFT magnitudes of one channel, summed into 4×4 blocks in `self.pooled`.
    fn pool_channel(&mut self, signal: &[f32]) -> Result<()> {
        self.pooled.fill(0.0);
        let win_offset = (N_FFT - WIN_LENGTH) / 2;
        let len = signal.len() as isize;
        for t in 0..self.num_frames {
            // Frame t covers padded samples [t·hop, t·hop + n_fft), i.e. original samples from
            // t·hop − n_fft/2; only the window's 400 non-zero taps matter.
            let start = (t * HOP_LENGTH) as isize - (N_FFT / 2) as isize + win_offset as isize;
            self.frame.fill(0.0);
            let lo = (-start).clamp(0, WIN_LENGTH as isize) as usize;
            let hi = (len - start).clamp(0, WIN_LENGTH as isize) as usize;
            if lo < hi {
                let src = &signal[(start + lo as isize) as usize..(start + hi as isize) as usize];
                let dst = &mut self.frame[win_offset + lo..win_offset + hi];
                for ((d, &s), &w) in dst.iter_mut().zip(src).zip(&self.window[lo..hi]) {
                    *d = s * w;
                }
            }
            self.fft
                .process_with_scratch(&mut self.frame, &mut self.spectrum, &mut self.scratch)
                .map_err(|e| Error::State(format!("spectrogram FFT failed: {e}")))?;
            // |X| as sqrt(re² + im²): `Complex::norm` uses `hypot`, several times slower.
            let col = t / POOL;
            for (row, block) in self.spectrum.chunks(POOL).enumerate() {
                let sum: f32 = block.iter().map(|c| (c.re * c.re + c.im * c.im).sqrt()).sum();
                self.pooled[row * self.num_cols + col] += sum;
            }
        }
        Ok(())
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
