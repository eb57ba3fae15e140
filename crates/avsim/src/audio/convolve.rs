//! Per-step binaural convolution with the SoundSpaces definition, by overlap-save.
//!
//! The source sound `x` loops forever from time 0 (and is silent before). At step `t` the agent
//! hears second `t` of `y = x_looped ∗ h` with the *current* binaural RIR `h` (two channels of
//! length `L`): `y[n]` for `n ∈ [t·sr, (t+1)·sr)`. That needs the source segment
//! `x[t·sr − L + 1 .. (t+1)·sr)`, which is `sr + L − 1` samples; one circular convolution of size
//! `N ≥ sr + L − 1` gives it exactly (the first `L − 1` outputs are the wrapped part and are
//! dropped). For `L ≤ sr` this equals SoundSpaces' "convolve the previous and current second with
//! the current RIR and keep the last second".
//!
//! Spectra are computed once and cached by the caller: the RIR spectrum per (receiver, heading)
//! ([`RirSpectrum`]), the source segment spectrum per (sound, [`SegmentKey`]) ([`SourceSpectrum`]):
//! because the source loops, segment `t` only depends on `(t·sr − L + 1) mod len` once it lies in
//! non-negative time, so a sound has at most `len` distinct steady segments (usually a handful)
//! plus the first `⌈(L − 1) / sr⌉` warm-up seconds that reach into silence.

use crate::audio::sample_rate::check_sample_rate;
use crate::{Error, Result};
use realfft::num_complex::Complex;
use realfft::{ComplexToReal, RealFftPlanner, RealToComplex};
use std::sync::Arc;

/// Number of RIR lengths a convolver may be planned for: the fractions `k / RIR_LEN_STEPS`
/// (k = 1 … `RIR_LEN_STEPS`) of the longest RIR. Few distinct lengths keep the FFT plans and the
/// source spectra (cached per length) few, while a room that decays in half a second still gets
/// an FFT a quarter smaller than the full one.
pub const RIR_LEN_STEPS: usize = 8;

/// The RIR length (samples) to plan a convolver for when the RIRs it will convolve reach `needed`
/// samples and none exceeds `max`: the smallest `⌈k · max / RIR_LEN_STEPS⌉ ≥ needed` (k ≥ 1), so
/// `max` itself when `needed > 7/8 · max`. `needed` is clamped to `1 … max`. Every length gives the
/// same convolution: an RIR shorter than the convolver's is zero-padded, which changes only the
/// rounding of the FFTs.
pub fn planned_rir_len(needed: usize, max: usize) -> usize {
    let max = max.max(1);
    let needed = needed.clamp(1, max);
    (1..=RIR_LEN_STEPS).map(|k| (k * max).div_ceil(RIR_LEN_STEPS)).find(|&len| len >= needed).unwrap_or(max)
}

/// The FFT size to use for at least `min_len` samples: the smallest `n ≥ min_len` whose prime
/// factors are all in {2, 3, 5, 7} and that is a multiple of `2^k`, the largest power of two
/// ≤ `min_len / 64` (clamped to 2 … 512).
///
/// RustFFT's AVX kernels are fastest on sizes with a large power-of-two factor: over the 16
/// convolver sizes of 16 kHz and 44.1 kHz (1/8 … 8/8 of a 1 s RIR), this rule's inverse real FFTs
/// take 9 % less time in all than those of the smallest 7-smooth sizes, up to 27 % at one size and
/// 8 % more at another (`cargo bench -p avsim --bench audio -- fft_size`; docs/BENCHMARKS.md). The
/// zero padding this adds is at most a few percent of `n` and changes only the FFTs' rounding.
pub fn next_fast_len(min_len: usize) -> usize {
    let factor = 1usize << (min_len / 64).clamp(2, 512).ilog2();
    let mut n = min_len.max(2).next_multiple_of(factor);
    while !is_7_smooth(n) {
        n += factor;
    }
    n
}

/// Whether every prime factor of `n ≥ 1` is 2, 3, 5 or 7.
pub fn is_7_smooth(mut n: usize) -> bool {
    for p in [2, 3, 5, 7] {
        while n % p == 0 {
            n /= p;
        }
    }
    n == 1
}

/// The spectrum of one binaural RIR (left and right ear), zero-padded to the convolver's FFT
/// size and pre-scaled by `1/N` so the inverse FFT needs no normalisation.
#[derive(Clone, Debug)]
pub struct RirSpectrum {
    fft_len: usize,
    left: Vec<Complex<f32>>,
    right: Vec<Complex<f32>>,
}

impl RirSpectrum {
    /// FFT size this spectrum was computed for (samples).
    pub fn fft_len(&self) -> usize {
        self.fft_len
    }

    /// Heap memory used, bytes (for cache budgets).
    pub fn size_bytes(&self) -> usize {
        (self.left.len() + self.right.len()) * std::mem::size_of::<Complex<f32>>()
    }
}

/// Which source segment a step needs: steps in [`SegmentKey::Warmup`] reach into the silence
/// before time 0 and are distinct per step; [`SegmentKey::Steady`] segments repeat with the loop
/// and are keyed by their start offset in the sound (samples). Use it (with the sound's id) as a
/// cache key for [`SourceSpectrum`]s.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash)]
pub enum SegmentKey {
    /// Step index `t` of a segment that starts before time 0.
    Warmup(u64),
    /// Start offset of the segment in the looped sound, samples in `[0, sound_len)`.
    Steady(u64),
}

/// The spectrum of the source segment heard at one step (mono), for the convolver's FFT size.
#[derive(Clone, Debug)]
pub struct SourceSpectrum {
    fft_len: usize,
    bins: Vec<Complex<f32>>,
}

impl SourceSpectrum {
    /// FFT size this spectrum was computed for (samples).
    pub fn fft_len(&self) -> usize {
        self.fft_len
    }

    /// Heap memory used, bytes (for cache budgets).
    pub fn size_bytes(&self) -> usize {
        self.bins.len() * std::mem::size_of::<Complex<f32>>()
    }
}

/// Overlap-save convolver for one (sample rate, maximum RIR length): plans the FFTs once and
/// holds the scratch buffers, so rendering a step does not allocate. `Clone` gives an independent
/// convolver (one per thread or env).
#[derive(Clone)]
pub struct StepConvolver {
    sample_rate_hz: u32,
    rir_len: usize,
    fft_len: usize,
    forward: Arc<dyn RealToComplex<f32>>,
    inverse: Arc<dyn ComplexToReal<f32>>,
    time: Vec<f32>,
    freq: Vec<Complex<f32>>,
    scratch_fwd: Vec<Complex<f32>>,
    scratch_inv: Vec<Complex<f32>>,
}

impl std::fmt::Debug for StepConvolver {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.debug_struct("StepConvolver")
            .field("sample_rate_hz", &self.sample_rate_hz)
            .field("rir_len", &self.rir_len)
            .field("fft_len", &self.fft_len)
            .finish()
    }
}

impl StepConvolver {
    /// A convolver producing `sample_rate_hz` samples per step (one second) for RIRs of at most
    /// `rir_len` samples (≥ 1; shorter RIRs are zero-padded). FFT size: the next fast size
    /// ≥ `sample_rate_hz + rir_len − 1`.
    pub fn new(sample_rate_hz: u32, rir_len: usize) -> Result<StepConvolver> {
        check_sample_rate(sample_rate_hz)?;
        if rir_len == 0 || rir_len > 60 * sample_rate_hz as usize {
            return Err(Error::invalid("rir_len", rir_len, "an RIR must have between 1 sample and 60 s"));
        }
        let fft_len = next_fast_len(sample_rate_hz as usize + rir_len - 1);
        let mut planner = RealFftPlanner::<f32>::new();
        let forward = planner.plan_fft_forward(fft_len);
        let inverse = planner.plan_fft_inverse(fft_len);
        Ok(StepConvolver {
            sample_rate_hz,
            rir_len,
            fft_len,
            time: forward.make_input_vec(),
            freq: forward.make_output_vec(),
            scratch_fwd: forward.make_scratch_vec(),
            scratch_inv: inverse.make_scratch_vec(),
            forward,
            inverse,
        })
    }

    /// Samples per step (one second), i.e. the sample rate in Hz.
    pub fn step_len(&self) -> usize {
        self.sample_rate_hz as usize
    }

    /// Maximum RIR length, samples.
    pub fn rir_len(&self) -> usize {
        self.rir_len
    }

    /// FFT size, samples.
    pub fn fft_len(&self) -> usize {
        self.fft_len
    }

    fn forward_time(&mut self) -> Result<Vec<Complex<f32>>> {
        self.forward
            .process_with_scratch(&mut self.time, &mut self.freq, &mut self.scratch_fwd)
            .map_err(|e| Error::State(format!("convolution FFT failed: {e}")))?;
        Ok(self.freq.clone())
    }

    /// The spectrum of a binaural RIR (`left`, `right`: equal lengths, 1 … `rir_len` samples).
    pub fn rir_spectrum(&mut self, left: &[f32], right: &[f32]) -> Result<RirSpectrum> {
        if left.len() != right.len() {
            return Err(Error::invalid("right", right.len(), format!("RIR channels differ (left has {})", left.len())));
        }
        if left.is_empty() || left.len() > self.rir_len {
            return Err(Error::invalid("rir length", left.len(), format!("expected 1 … {} samples", self.rir_len)));
        }
        let scale = 1.0 / self.fft_len as f32;
        let mut channel = |h: &[f32]| -> Result<Vec<Complex<f32>>> {
            self.time.fill(0.0);
            for (d, &s) in self.time.iter_mut().zip(h) {
                *d = s * scale;
            }
            self.forward_time()
        };
        let left = channel(left)?;
        let right = channel(right)?;
        Ok(RirSpectrum { fft_len: self.fft_len, left, right })
    }

    /// Which segment of a `sound_len`-sample looped sound step `t` needs (the cache key of
    /// [`StepConvolver::source_spectrum`]). `sound_len` must be ≥ 1.
    pub fn segment_key(&self, sound_len: usize, t: u64) -> SegmentKey {
        let start = t as i128 * self.sample_rate_hz as i128 - (self.rir_len as i128 - 1);
        if start < 0 {
            SegmentKey::Warmup(t)
        } else {
            SegmentKey::Steady((start % sound_len.max(1) as i128) as u64)
        }
    }

    /// The spectrum of the looped source segment `x[t·sr − L + 1 .. (t+1)·sr)` needed at step `t`
    /// (zeros before time 0). `sound` is the mono source at this convolver's sample rate.
    pub fn source_spectrum(&mut self, sound: &[f32], t: u64) -> Result<SourceSpectrum> {
        if sound.is_empty() {
            return Err(Error::invalid("sound", "0 samples", "a source sound needs at least one sample"));
        }
        let seg_len = self.sample_rate_hz as usize + self.rir_len - 1;
        let period = sound.len();
        let start = t as i128 * self.sample_rate_hz as i128 - (self.rir_len as i128 - 1);
        self.time.fill(0.0);
        // Skip the part in negative time, then copy the looped sound in contiguous runs.
        let skip = (-start).max(0) as usize;
        let mut m = skip.min(seg_len);
        let mut pos = ((start + m as i128) % period as i128) as usize;
        while m < seg_len {
            let run = (period - pos).min(seg_len - m);
            self.time[m..m + run].copy_from_slice(&sound[pos..pos + run]);
            m += run;
            pos = 0;
        }
        let bins = self.forward_time()?;
        Ok(SourceSpectrum { fft_len: self.fft_len, bins })
    }

    /// Renders one step: `out_left`, `out_right` (each [`StepConvolver::step_len`] samples) receive
    /// second `t` of the looped source (whose segment spectrum is `src`) convolved with `rir`.
    pub fn render(
        &mut self,
        src: &SourceSpectrum,
        rir: &RirSpectrum,
        out_left: &mut [f32],
        out_right: &mut [f32],
    ) -> Result<()> {
        self.render_coloured(src, rir, None, out_left, out_right)
    }

    /// [`StepConvolver::render`] through a complex gain per frequency bin as well (`fft_len / 2 + 1`
    /// values, a `SoundColour`'s `bin_gains`), or none.
    pub fn render_coloured(
        &mut self,
        src: &SourceSpectrum,
        rir: &RirSpectrum,
        bin_gains: Option<&[Complex<f32>]>,
        out_left: &mut [f32],
        out_right: &mut [f32],
    ) -> Result<()> {
        if let Some(gains) = bin_gains.filter(|g| g.len() != self.freq.len()) {
            let expected = format!("expected {} (FFT size {})", self.freq.len(), self.fft_len);
            return Err(Error::invalid("bin_gains", gains.len(), expected));
        }
        if src.fft_len != self.fft_len || rir.fft_len != self.fft_len {
            return Err(Error::invalid(
                "spectrum fft_len",
                format!("{} / {}", src.fft_len, rir.fft_len),
                format!("this convolver uses FFT size {}", self.fft_len),
            ));
        }
        let step = self.step_len();
        for (name, len) in [("out_left", out_left.len()), ("out_right", out_right.len())] {
            if len != step {
                return Err(Error::invalid(name, len, format!("expected {step} samples (one second)")));
            }
        }
        let offset = self.rir_len - 1;
        for (h, out) in [(&rir.left, out_left), (&rir.right, out_right)] {
            for ((f, &s), &hk) in self.freq.iter_mut().zip(&src.bins).zip(h) {
                *f = s * hk;
            }
            if let Some(gains) = bin_gains {
                self.freq.iter_mut().zip(gains).for_each(|(f, &g)| *f *= g);
            }
            // The DC and Nyquist bins of a product of real spectra are real up to rounding; the
            // inverse real FFT insists that their imaginary parts be exactly zero.
            if let Some(first) = self.freq.first_mut() {
                first.im = 0.0;
            }
            if let Some(last) = self.freq.last_mut() {
                last.im = 0.0;
            }
            self.inverse
                .process_with_scratch(&mut self.freq, &mut self.time, &mut self.scratch_inv)
                .map_err(|e| Error::State(format!("inverse convolution FFT failed: {e}")))?;
            out.copy_from_slice(&self.time[offset..offset + step]);
        }
        Ok(())
    }

    /// Convenience without caching: step `t` of `sound` looped through the RIR (`left`, `right`).
    pub fn step(
        &mut self,
        sound: &[f32],
        rir_left: &[f32],
        rir_right: &[f32],
        t: u64,
        out_left: &mut [f32],
        out_right: &mut [f32],
    ) -> Result<()> {
        let rir = self.rir_spectrum(rir_left, rir_right)?;
        let src = self.source_spectrum(sound, t)?;
        self.render(&src, &rir, out_left, out_right)
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn fast_sizes() {
        assert_eq!(next_fast_len(31_999), 32_000);
        assert_eq!(next_fast_len(88_199), 89_600);
        assert_eq!(next_fast_len(17_999), 18_432);
        assert_eq!(next_fast_len(11), 12);
        assert_eq!(next_fast_len(1), 2);
        assert_eq!(next_fast_len(97), 98);
        for min_len in (1..300_000).step_by(997) {
            let n = next_fast_len(min_len);
            let factor = 1 << (min_len / 64).clamp(2, 512).ilog2();
            assert!(n >= min_len && n % factor == 0 && is_7_smooth(n), "{min_len} → {n}");
            // The smallest such size: no smaller multiple of the factor qualifies.
            assert!((min_len.next_multiple_of(factor)..n).step_by(factor).all(|m| !is_7_smooth(m)), "{min_len} → {n}");
            assert!(n <= min_len + min_len / 8 + factor, "{min_len} → {n}: too much padding");
        }
    }

    #[test]
    fn planned_lengths_cover_the_rir_on_few_steps() {
        let max = 16_000;
        assert_eq!(planned_rir_len(8_000, max), 8_000);
        assert_eq!(planned_rir_len(8_001, max), 10_000);
        assert_eq!(planned_rir_len(14_001, max), max);
        assert_eq!(planned_rir_len(0, max), 2_000);
        assert_eq!(planned_rir_len(99_999, max), max);
        let mut seen = std::collections::BTreeSet::new();
        for needed in 1..=max {
            let len = planned_rir_len(needed, max);
            assert!(len >= needed && len <= max, "{needed} → {len}");
            seen.insert(len);
        }
        assert_eq!(seen.len(), RIR_LEN_STEPS);
        assert_eq!(planned_rir_len(1, 1), 1);
        assert_eq!(planned_rir_len(5, 0), 1);
    }

    #[test]
    fn a_shorter_plan_renders_the_same_step() {
        // An RIR of 0.3 s through convolvers planned for 0.375 s and 1 s: the same second, up to
        // the rounding of two FFT sizes (rustfft's error grows like log N · ε).
        let sr = 8_000;
        let sound: Vec<f32> = (0..19_123).map(|n| ((n * 7919 % 1000) as f32 / 500.0 - 1.0) * 0.5).collect();
        let rir_len = 2_400;
        let left: Vec<f32> = (0..rir_len).map(|n| (-(n as f32) / 600.0).exp() * ((n % 13) as f32 - 6.0)).collect();
        let right: Vec<f32> = left.iter().rev().map(|x| x * 0.5).collect();
        let mut short = StepConvolver::new(sr, planned_rir_len(rir_len, sr as usize)).unwrap();
        let mut full = StepConvolver::new(sr, sr as usize).unwrap();
        assert!(short.fft_len() < full.fft_len());
        let n = sr as usize;
        let (mut a, mut b, mut c, mut d) = (vec![0.0; n], vec![0.0; n], vec![0.0; n], vec![0.0; n]);
        for t in [0, 1, 2, 5] {
            short.step(&sound, &left, &right, t, &mut a, &mut b).unwrap();
            full.step(&sound, &left, &right, t, &mut c, &mut d).unwrap();
            let peak = c.iter().chain(&d).fold(0.0f32, |m, x| m.max(x.abs()));
            let err = a.iter().zip(&c).chain(b.iter().zip(&d)).fold(0.0f32, |m, (x, y)| m.max((x - y).abs()));
            assert!(peak > 1.0 && err <= 2e-6 * peak, "step {t}: error {err} of peak {peak}");
        }
    }

    #[test]
    fn segment_keys_repeat_with_the_loop() {
        let conv = StepConvolver::new(8_000, 100).unwrap();
        assert_eq!(conv.segment_key(16_000, 0), SegmentKey::Warmup(0));
        assert_eq!(conv.segment_key(16_000, 1), SegmentKey::Steady(7_901));
        assert_eq!(conv.segment_key(16_000, 3), conv.segment_key(16_000, 1));
    }
}
