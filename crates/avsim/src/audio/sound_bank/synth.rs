//! Small synthesis toolkit shared by the sound families: oscillators, envelopes, filters, noise,
//! loop-aware cross-fading and loudness normalisation. Everything works at [`SYNTH_RATE_HZ`].

use rand::RngExt;
use rand_chacha::ChaCha8Rng;
use std::f32::consts::TAU;

/// Sample rate at which the built-in sounds are synthesised, Hz.
pub const SYNTH_RATE_HZ: u32 = 44_100;
/// [`SYNTH_RATE_HZ`] as `f32`.
pub const SR: f32 = SYNTH_RATE_HZ as f32;
/// Highest partial frequency the additive oscillators emit, Hz (below the Nyquist frequency).
const MAX_PARTIAL_HZ: f32 = 18_000.0;

/// Number of samples in `seconds`.
pub fn samples(seconds: f32) -> usize {
    (seconds * SR).round().max(1.0) as usize
}

/// Uniform value in `[lo, hi)`.
pub fn uniform(rng: &mut ChaCha8Rng, lo: f32, hi: f32) -> f32 {
    lo + (hi - lo) * rng.random::<f32>()
}

/// Uniform white noise in [−1, 1).
pub fn white(rng: &mut ChaCha8Rng) -> f32 {
    2.0 * rng.random::<f32>() - 1.0
}

/// Adds `gain · Σ_k a_k sin(2π k f t)` of a tone of frequency `freq_hz` starting at `start`
/// (samples) for `len` samples, with amplitude envelope `env(t_seconds)`. `partials` are
/// (harmonic ratio, amplitude) pairs; partials above 18 kHz are skipped.
pub fn add_tone(
    out: &mut [f32],
    start: usize,
    len: usize,
    freq_hz: f32,
    partials: &[(f32, f32)],
    gain: f32,
    env: impl Fn(f32) -> f32,
) {
    let end = (start + len).min(out.len());
    for (ratio, amp) in partials {
        let f = freq_hz * ratio;
        if f >= MAX_PARTIAL_HZ || f <= 0.0 {
            continue;
        }
        let cycles_per_sample = f as f64 / SR as f64;
        for (i, o) in out[start.min(end)..end].iter_mut().enumerate() {
            let t = i as f32 / SR;
            let phase = (cycles_per_sample * i as f64).fract() as f32;
            *o += gain * amp * (TAU * phase).sin() * env(t);
        }
    }
}

/// Adds a tone whose frequency follows `freq(t_seconds)` (phase integrated sample by sample).
pub fn add_sweep(
    out: &mut [f32],
    start: usize,
    len: usize,
    partials: &[(f32, f32)],
    gain: f32,
    freq: impl Fn(f32) -> f32,
    env: impl Fn(f32) -> f32,
) {
    let end = (start + len).min(out.len());
    let mut phase = 0.0f64;
    for (i, o) in out[start.min(end)..end].iter_mut().enumerate() {
        let t = i as f32 / SR;
        let f = freq(t);
        let mut v = 0.0;
        for (ratio, amp) in partials {
            if f * ratio < MAX_PARTIAL_HZ {
                v += amp * ((phase * *ratio as f64).fract() as f32 * TAU).sin();
            }
        }
        *o += gain * v * env(t);
        phase += (f / SR) as f64;
    }
}

/// Attack–decay envelope: linear rise over `attack_s`, then `exp(−(t − attack)/decay_s)`.
pub fn attack_decay(t: f32, attack_s: f32, decay_s: f32) -> f32 {
    if t < attack_s {
        t / attack_s.max(1e-6)
    } else {
        (-(t - attack_s) / decay_s.max(1e-6)).exp()
    }
}

/// Gate envelope of length `len_s` with linear ramps of `ramp_s` at both ends.
pub fn gate(t: f32, len_s: f32, ramp_s: f32) -> f32 {
    if t < 0.0 || t > len_s {
        0.0
    } else {
        (t / ramp_s).min((len_s - t) / ramp_s).min(1.0)
    }
}

/// Harmonic partials 1..=n with amplitudes `1 / k^tilt`.
pub fn harmonics(n: usize, tilt: f32) -> Vec<(f32, f32)> {
    (1..=n).map(|k| (k as f32, 1.0 / (k as f32).powf(tilt))).collect()
}

/// Odd harmonics 1, 3, 5, … (square-like) up to `n` partials with amplitudes `1/k`.
pub fn odd_harmonics(n: usize) -> Vec<(f32, f32)> {
    (0..n).map(|i| ((2 * i + 1) as f32, 1.0 / (2 * i + 1) as f32)).collect()
}

/// RBJ biquad filter (direct form I).
#[derive(Clone, Copy, Debug)]
pub struct Biquad {
    b: [f32; 3],
    a: [f32; 2],
    x: [f32; 2],
    y: [f32; 2],
}

impl Biquad {
    fn from_coeffs(b0: f32, b1: f32, b2: f32, a0: f32, a1: f32, a2: f32) -> Biquad {
        Biquad { b: [b0 / a0, b1 / a0, b2 / a0], a: [a1 / a0, a2 / a0], x: [0.0; 2], y: [0.0; 2] }
    }

    /// Band-pass (constant 0 dB peak gain) at `freq_hz` with quality factor `q`.
    pub fn bandpass(freq_hz: f32, q: f32) -> Biquad {
        let w = TAU * freq_hz.clamp(10.0, 0.45 * SR) / SR;
        let alpha = w.sin() / (2.0 * q);
        Biquad::from_coeffs(alpha, 0.0, -alpha, 1.0 + alpha, -2.0 * w.cos(), 1.0 - alpha)
    }

    /// Low-pass at `freq_hz` with quality factor `q` (0.707 for Butterworth).
    pub fn lowpass(freq_hz: f32, q: f32) -> Biquad {
        let w = TAU * freq_hz.clamp(10.0, 0.45 * SR) / SR;
        let alpha = w.sin() / (2.0 * q);
        let c = w.cos();
        Biquad::from_coeffs((1.0 - c) / 2.0, 1.0 - c, (1.0 - c) / 2.0, 1.0 + alpha, -2.0 * c, 1.0 - alpha)
    }

    /// High-pass at `freq_hz` with quality factor `q`.
    pub fn highpass(freq_hz: f32, q: f32) -> Biquad {
        let w = TAU * freq_hz.clamp(10.0, 0.45 * SR) / SR;
        let alpha = w.sin() / (2.0 * q);
        let c = w.cos();
        Biquad::from_coeffs((1.0 + c) / 2.0, -(1.0 + c), (1.0 + c) / 2.0, 1.0 + alpha, -2.0 * c, 1.0 - alpha)
    }

    /// Replaces the coefficients with those of `other`, keeping the filter state (for moving
    /// formants).
    pub fn retune(&mut self, other: Biquad) {
        self.b = other.b;
        self.a = other.a;
    }

    /// Filters one sample.
    pub fn process(&mut self, x: f32) -> f32 {
        let y = self.b[0] * x + self.b[1] * self.x[0] + self.b[2] * self.x[1]
            - self.a[0] * self.y[0]
            - self.a[1] * self.y[1];
        self.x = [x, self.x[0]];
        self.y = [y, self.y[0]];
        y
    }

    /// Filters a whole buffer in place.
    pub fn run(&mut self, buf: &mut [f32]) {
        for v in buf.iter_mut() {
            *v = self.process(*v);
        }
    }
}

/// Adds a noise burst filtered by `filter`, starting at `start` for `len` samples with envelope
/// `env(t_seconds)`.
pub fn add_noise_burst(
    out: &mut [f32],
    rng: &mut ChaCha8Rng,
    start: usize,
    len: usize,
    mut filter: Biquad,
    gain: f32,
    env: impl Fn(f32) -> f32,
) {
    let end = (start + len).min(out.len());
    for (i, o) in out[start.min(end)..end].iter_mut().enumerate() {
        *o += gain * filter.process(white(rng)) * env(i as f32 / SR);
    }
}

/// Karplus–Strong plucked string at `freq_hz`, `len` samples, decay factor `damping` (≈ 0.996).
pub fn pluck(rng: &mut ChaCha8Rng, freq_hz: f32, len: usize, damping: f32) -> Vec<f32> {
    let period = (SR / freq_hz.max(20.0)).round().max(2.0) as usize;
    let mut line: Vec<f32> = (0..period).map(|_| white(rng)).collect();
    let mut out = Vec::with_capacity(len);
    let mut idx = 0;
    for _ in 0..len {
        let next = (idx + 1) % period;
        let v = line[idx];
        line[idx] = damping * 0.5 * (v + line[next]);
        out.push(v);
        idx = next;
    }
    out
}

/// Makes the sound loop without a click: the last `fade_len` samples are cross-faded into the
/// first ones and removed, so the end flows continuously into the start.
pub fn loop_crossfade(mut x: Vec<f32>, fade_len: usize) -> Vec<f32> {
    let fade = fade_len.min(x.len() / 4);
    if fade == 0 {
        return x;
    }
    let n = x.len() - fade;
    for i in 0..fade {
        let a = i as f32 / fade as f32;
        x[i] = x[i] * a + x[n + i] * (1.0 - a);
    }
    x.truncate(n);
    x
}

/// Removes the mean, scales to an RMS of 0.1 (−20 dBFS) and then down if needed so that the peak
/// stays ≤ 0.95.
pub fn normalise(mut x: Vec<f32>) -> Vec<f32> {
    let mean = x.iter().map(|&v| v as f64).sum::<f64>() / x.len().max(1) as f64;
    x.iter_mut().for_each(|v| *v -= mean as f32);
    let rms = (x.iter().map(|&v| (v as f64).powi(2)).sum::<f64>() / x.len().max(1) as f64).sqrt();
    if rms <= 1e-12 {
        return x;
    }
    let mut gain = 0.1 / rms as f32;
    let peak = x.iter().fold(0.0f32, |m, v| m.max(v.abs()));
    if peak * gain > 0.95 {
        gain = 0.95 / peak;
    }
    x.iter_mut().for_each(|v| *v *= gain);
    x
}
