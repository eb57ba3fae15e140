//! Modal synthesis of struck objects: a strike is a short force pulse, and the object answers
//! with its modes, exponentially decaying sinusoids at its own (generally inharmonic)
//! frequencies. Bells, gongs, tone bars, doors, floors, key caps, window glass and roofs under
//! rain are built this way; what differs is the mode set ([`SHELL_RATIOS`], [`BAR_RATIOS`],
//! [`random_modes`]) and how hard the strike is (a short contact excites the high modes, a soft
//! one only the low).

use super::synth::{click_gain_for, uniform, SR};
use rand_chacha::ChaCha8Rng;
use std::f64::consts::TAU;

/// One mode of vibration.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Mode {
    /// Frequency, Hz.
    pub freq_hz: f32,
    /// Amplitude for a unit-area strike.
    pub amp: f32,
    /// Time for the amplitude to fall by 1/e, seconds.
    pub decay_s: f32,
}

/// Partial ratios of a hemispherical shell — a bell dome or gong — in its bending modes
/// m = 2…7: `f_m ∝ m(m² − 1)/√(m² + 1)` (Rayleigh), normalised to the lowest.
pub const SHELL_RATIOS: [f32; 6] = [1.0, 2.828, 5.424, 8.771, 12.87, 17.69];

/// Partial ratios of a free–free bar — a chime tube or doorbell tone bar: `(2n + 1)²/9`
/// approximately (Euler–Bernoulli), normalised to the lowest.
pub const BAR_RATIOS: [f32; 5] = [1.0, 2.756, 5.404, 8.933, 13.345];

/// Modes at `f0_hz · ratios[k]` with amplitudes `amps[k]` and decays `decay0_s / ratio^decay_tilt`
/// (higher modes die sooner), each split into a doublet `split` (a fraction) apart: real domes
/// and bars are not perfectly symmetric, so every partial beats slowly.
pub fn tuned_modes(f0_hz: f32, ratios: &[f32], amps: &[f32], decay0_s: f32, decay_tilt: f32, split: f32) -> Vec<Mode> {
    let mut modes = Vec::with_capacity(2 * ratios.len());
    for (&ratio, &amp) in ratios.iter().zip(amps) {
        let decay_s = decay0_s / ratio.powf(decay_tilt);
        for side in [-0.5f32, 0.5] {
            modes.push(Mode { freq_hz: f0_hz * ratio * (1.0 + side * split), amp: 0.5 * amp, decay_s });
        }
    }
    modes
}

/// `count` modes of an irregular body (a door panel, a floor, a table top) spread log-uniformly
/// over `[lo_hz, hi_hz]`, with decays from the loss factor, `decay = q / (π f)` (a wooden panel
/// has q ≈ 20–60, steel hundreds), and amplitudes `√(f/lo)` times a random factor. A plate's
/// modes are evenly spaced in frequency and each stores energy ∝ decay ∝ 1/f, so it rings with
/// about equal energy per octave; these few log-spaced modes, louder as they rise, do the same.
pub fn random_modes(rng: &mut ChaCha8Rng, count: usize, lo_hz: f32, hi_hz: f32, q: f32) -> Vec<Mode> {
    (0..count)
        .map(|_| {
            let f = lo_hz * (hi_hz / lo_hz).powf(uniform(rng, 0.0, 1.0));
            let amp = (f / lo_hz).sqrt() * uniform(rng, 0.4, 1.0);
            Mode { freq_hz: f, amp, decay_s: q / (std::f32::consts::PI * f) }
        })
        .collect()
}

/// Adds a strike into an excitation buffer: a half-sine force pulse of unit area times
/// `strength`, lasting `contact_s` from `at_s`. Its spectrum is flat up to about `1/(2·contact_s)`
/// and falls steeply above, so a hard, short contact (0.1 ms, metal on metal) excites modes up
/// to several kHz and a soft one (3 ms, a fist on a door) hardly above a few hundred Hz.
pub fn add_strike(excitation: &mut [f32], at_s: f32, strength: f32, contact_s: f32) {
    let start = (at_s.max(0.0) * SR) as usize;
    let len = ((contact_s * SR).round() as usize).max(1);
    let norm = std::f32::consts::PI / (2.0 * len as f32);
    for (i, e) in excitation.iter_mut().skip(start).take(len).enumerate() {
        *e += strength * norm * (std::f32::consts::PI * (i as f32 + 0.5) / len as f32).sin();
    }
}

/// Magnitude of the spectrum of a unit-area half-sine pulse of duration `contact_s` at `f_hz`:
/// `|cos(π f T)| / |1 − (2 f T)²|` (π/4 where the denominator vanishes).
pub fn pulse_gain(f_hz: f32, contact_s: f32) -> f32 {
    let x = 2.0 * f_hz * contact_s;
    if (1.0 - x * x).abs() < 1e-3 {
        std::f32::consts::FRAC_PI_4
    } else {
        ((std::f32::consts::FRAC_PI_2 * x).cos() / (1.0 - x * x)).abs()
    }
}

/// Energy (sum of squares of the samples) of the ring of `modes` after one unit strike of
/// duration `contact_s`: `Σ (amp · pulse_gain)² · decay · SR / 4` (modes summed incoherently).
pub fn strike_energy(modes: &[Mode], contact_s: f32) -> f32 {
    modes.iter().map(|m| (m.amp * pulse_gain(m.freq_hz, contact_s)).powi(2) * m.decay_s * SR / 4.0).sum()
}

/// Onset RMS of an [`add_click`](super::synth::add_click) decaying over `decay_s` that carries
/// `share` (0–1) of the energy of a unit strike on `modes` plus the click: how loud the contact
/// is against the body it strikes.
pub fn click_gain(modes: &[Mode], contact_s: f32, decay_s: f32, share: f32) -> f32 {
    click_gain_for(strike_energy(modes, contact_s), decay_s, share)
}

/// Adds `gain · Σ_modes amp · (excitation ∗ e^{−t/decay} sin 2πft)` to `out`: every mode driven
/// by the whole excitation buffer (each a two-pole resonator whose impulse response is that
/// decaying sinusoid), so strikes landing while the object still rings add to its ringing as a
/// real bell's do. Cost: a few operations per mode and sample, whatever the number of strikes.
pub fn add_resonance(out: &mut [f32], excitation: &[f32], modes: &[Mode], gain: f32) {
    let len = out.len().min(excitation.len());
    for mode in modes {
        if mode.freq_hz <= 0.0 || mode.freq_hz >= 0.45 * SR {
            continue;
        }
        let w = TAU * mode.freq_hz as f64 / SR as f64;
        let r = (-1.0 / (mode.decay_s.max(1e-5) as f64 * SR as f64)).exp();
        let (a1, a2, b1) = (2.0 * r * w.cos(), -r * r, r * w.sin());
        let g = (gain * mode.amp) as f64;
        let (mut y1, mut y2, mut x1) = (0.0f64, 0.0f64, 0.0f64);
        for (o, &x) in out[..len].iter_mut().zip(excitation) {
            let y = a1 * y1 + a2 * y2 + b1 * x1;
            *o += (g * y) as f32;
            y2 = y1;
            y1 = y;
            x1 = x as f64;
        }
    }
}

/// Adds the free ring of `modes` struck once (unit area) at sample `start`, times
/// `gain · env(t_seconds)` (e.g. a damper falling after a piano key is released); each mode stops
/// once it has decayed by 80 dB or at `len` samples.
pub fn add_modes(out: &mut [f32], start: usize, len: usize, modes: &[Mode], gain: f32, env: impl Fn(f32) -> f32) {
    let end = (start + len).min(out.len());
    if start >= end {
        return;
    }
    let envelope: Vec<f32> = (0..end - start).map(|i| gain * env(i as f32 / SR)).collect();
    for mode in modes {
        if mode.freq_hz <= 0.0 || mode.freq_hz >= 0.45 * SR {
            continue;
        }
        let n = ((9.2 * mode.decay_s * SR) as usize).min(end - start);
        let w = TAU * mode.freq_hz as f64 / SR as f64;
        let r = (-1.0 / (mode.decay_s.max(1e-5) as f64 * SR as f64)).exp();
        // The phasor r^i e^{iwi}, advanced by one complex multiplication per sample.
        let (step_re, step_im) = (r * w.cos(), r * w.sin());
        let (mut re, mut im) = (1.0f64, 0.0f64);
        for (o, e) in out[start..start + n].iter_mut().zip(&envelope) {
            *o += mode.amp * e * im as f32;
            (re, im) = (re * step_re - im * step_im, re * step_im + im * step_re);
        }
    }
}
