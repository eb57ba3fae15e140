//! Small synthesis toolkit shared by the sound families: oscillators (sine partials and
//! band-limited harmonic series), envelopes, filters, white and pink noise, broadband contact
//! clicks, loop-aware cross-fading and loudness normalisation. Everything works at
//! [`SYNTH_RATE_HZ`]. Struck objects (modes excited by strikes) live in `modal.rs`.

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

/// Cuts (or zero-extends) `x` to `seconds`.
pub fn truncate_to(mut x: Vec<f32>, seconds: f32) -> Vec<f32> {
    x.resize(samples(seconds), 0.0);
    x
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

/// Amplitudes `k^−tilt` of harmonics k = 1..=n, for [`add_harmonic_sweep`] (tilt 1 is a
/// sawtooth, 0 an impulse train).
pub fn harmonic_amps(n: usize, tilt: f32) -> Vec<f32> {
    (1..=n).map(|k| (k as f32).powf(-tilt)).collect()
}

/// Adds a band-limited harmonic series `Σ_k amps[k−1] sin(2π k φ(t))` whose fundamental follows
/// `freq(t_seconds)` (Hz), times `gain · env(t_seconds)`. Harmonics fade out between 80 % and
/// 100 % of 18 kHz, so a sweep never aliases and never clicks as harmonics come and go. The
/// harmonics come from the Chebyshev recurrence `sin kθ = 2 cos θ sin (k−1)θ − sin (k−2)θ`: a
/// hundred harmonics cost about as much as a few sines.
pub fn add_harmonic_sweep(
    out: &mut [f32],
    start: usize,
    len: usize,
    amps: &[f32],
    gain: f32,
    freq: impl Fn(f32) -> f32,
    env: impl Fn(f32) -> f32,
) {
    let end = (start + len).min(out.len());
    let fade_from = 0.8 * MAX_PARTIAL_HZ;
    let mut phase = 0.0f64;
    for (i, o) in out[start.min(end)..end].iter_mut().enumerate() {
        let t = i as f32 / SR;
        let f = freq(t).max(1.0);
        let theta = (phase.fract() as f32) * TAU;
        let (s1, c) = theta.sin_cos();
        let (mut prev, mut cur) = (0.0f32, s1);
        let mut v = 0.0f32;
        for (k, amp) in amps.iter().enumerate() {
            let fk = f * (k + 1) as f32;
            if fk >= MAX_PARTIAL_HZ {
                break;
            }
            let taper = ((MAX_PARTIAL_HZ - fk) / (MAX_PARTIAL_HZ - fade_from)).min(1.0);
            v += amp * taper * cur;
            let next = 2.0 * c * cur - prev;
            prev = cur;
            cur = next;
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

/// Pink (−3 dB/octave) noise from white noise, Paul Kellet's economy filter: the spectrum of
/// wind, water, fans and engine noise, which white noise overstates in the highs and low-passed
/// noise understates.
#[derive(Clone, Copy, Debug, Default)]
pub struct PinkNoise {
    b: [f32; 3],
}

impl PinkNoise {
    /// A pink-noise generator with zero state.
    pub fn new() -> PinkNoise {
        PinkNoise::default()
    }

    /// Next sample (roughly unit variance in the audible band).
    pub fn next(&mut self, rng: &mut ChaCha8Rng) -> f32 {
        let w = white(rng);
        self.b[0] = 0.99765 * self.b[0] + w * 0.0990460;
        self.b[1] = 0.96300 * self.b[1] + w * 0.2965164;
        self.b[2] = 0.57000 * self.b[2] + w * 1.0526913;
        0.25 * (self.b[0] + self.b[1] + self.b[2] + w * 0.1848)
    }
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

    /// Peaking equaliser: `gain_db` at `freq_hz` with quality factor `q`, 0 dB far from it (a
    /// horn's, a piezo disc's or a body's resonance).
    pub fn peaking(freq_hz: f32, q: f32, gain_db: f32) -> Biquad {
        let w = TAU * freq_hz.clamp(10.0, 0.45 * SR) / SR;
        let alpha = w.sin() / (2.0 * q);
        let a = 10f32.powf(gain_db / 40.0);
        let c = w.cos();
        Biquad::from_coeffs(1.0 + alpha * a, -2.0 * c, 1.0 - alpha * a, 1.0 + alpha / a, -2.0 * c, 1.0 - alpha / a)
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

/// Adds white noise band-limited to `[lo_hz, hi_hz]` (second-order high-pass then low-pass),
/// starting at `start` for `len` samples, times `gain · env(t_seconds)`.
#[allow(clippy::too_many_arguments)]
pub fn add_band_noise(
    out: &mut [f32],
    rng: &mut ChaCha8Rng,
    start: usize,
    len: usize,
    lo_hz: f32,
    hi_hz: f32,
    gain: f32,
    env: impl Fn(f32) -> f32,
) {
    let (mut hp, mut lp) = (Biquad::highpass(lo_hz, 0.707), Biquad::lowpass(hi_hz, 0.707));
    let end = (start + len).min(out.len());
    for (i, o) in out[start.min(end)..end].iter_mut().enumerate() {
        *o += gain * lp.process(hp.process(white(rng))) * env(i as f32 / SR);
    }
}

/// Adds a contact click at `at_s`: white noise in `[lo_hz, hi_hz]` with an instant attack and an
/// exponential decay of `decay_s` — the broadband transient of a hard contact (clapper on a
/// gong, heel on tiles, knuckle on wood), which spreads over several kHz whatever the struck
/// body's own modes are. `gain` is the click's RMS amplitude at its onset, whatever the band, so
/// its energy (sum of squares) is [`click_energy`]`(gain, decay_s)`.
#[allow(clippy::too_many_arguments)]
pub fn add_click(out: &mut [f32], rng: &mut ChaCha8Rng, at_s: f32, decay_s: f32, lo_hz: f32, hi_hz: f32, gain: f32) {
    let start = (at_s.max(0.0) * SR) as usize;
    // Uniform white noise has variance 1/3 over the whole band up to SR/2.
    let band_rms = ((hi_hz - lo_hz).max(1.0) / (0.5 * SR) / 3.0).sqrt();
    let gain = gain / band_rms;
    add_band_noise(out, rng, start, samples(8.0 * decay_s), lo_hz, hi_hz, gain, |t| (-t / decay_s).exp());
}

/// Energy (sum of squares of the samples) of an [`add_click`] of onset RMS `gain` decaying over
/// `decay_s`: `gain² · decay · SR / 2`.
pub fn click_energy(gain: f32, decay_s: f32) -> f32 {
    gain * gain * decay_s * SR / 2.0
}

/// Onset RMS of an [`add_click`] decaying over `decay_s` that carries `share` (0–1) of the
/// energy of itself plus a sound of energy `other_energy` (sum of squares): how loud a contact
/// is against the note or body it starts.
pub fn click_gain_for(other_energy: f32, decay_s: f32, share: f32) -> f32 {
    let share = share.clamp(0.0, 0.99);
    (share / (1.0 - share) * other_energy / click_energy(1.0, decay_s)).sqrt()
}

/// Energy (sum of squares) of `x`.
pub fn energy(x: &[f32]) -> f32 {
    x.iter().map(|v| v * v).sum()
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
