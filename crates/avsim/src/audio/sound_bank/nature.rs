//! Water and rain: broadband noise textures (turbulent flow, spray, the hiss of many distant
//! drops) with bubbles and drops on top. Flowing water and rain are among the most broadband
//! everyday sounds: most of their energy lies above 1 kHz and much above 4 kHz.

use super::modal::{add_resonance, add_strike, random_modes};
use super::synth::*;
use rand_chacha::ChaCha8Rng;

/// A bubble or drop: a sine at `freq_hz` (the Minnaert resonance of a bubble, 3.3 kHz·mm over its
/// radius) gliding up by `rise` (fraction) while decaying.
fn bubble(out: &mut [f32], at_s: f32, freq_hz: f32, rise: f32, decay_s: f32, gain: f32) {
    add_sweep(
        out,
        samples(at_s),
        samples(decay_s * 6.0),
        &[(1.0, 1.0)],
        gain,
        move |t| freq_hz * (1.0 + rise * t / decay_s),
        move |t| attack_decay(t, 0.0005, decay_s),
    );
}

/// Fills `out` with pink noise band-limited to `[lo_hz, hi_hz]`, slowly amplitude-modulated
/// (±30 %), times `gain`.
fn noise_bed(out: &mut [f32], rng: &mut ChaCha8Rng, lo_hz: f32, hi_hz: f32, gain: f32) {
    let mod_hz = uniform(rng, 0.2, 0.8);
    let (mut hp, mut lp) = (Biquad::highpass(lo_hz, 0.707), Biquad::lowpass(hi_hz, 0.707));
    let mut pink = PinkNoise::new();
    for (i, o) in out.iter_mut().enumerate() {
        let t = i as f32 / SR;
        let am = 1.0 + 0.3 * (std::f32::consts::TAU * mod_hz * t).sin();
        *o += gain * am * lp.process(hp.process(pink.next(rng)));
    }
}

/// Water: a stream, a running tap, a glass being filled, a dripping tap and a boiling kettle.
/// Flow noise spans 200 Hz – 10 kHz (the tap's spray higher still); bubbles sit at 0.3–4 kHz;
/// each drip is a rising bubble plus the splash's broadband click.
pub fn water(variant: usize, rng: &mut ChaCha8Rng) -> Vec<f32> {
    let len = uniform(rng, 3.0, 6.0);
    let mut out = vec![0.0; samples(len)];
    let (bed_hz, bed_gain, bubbles_per_s) = match variant % 5 {
        0 => ((200.0, 9000.0), 0.5, 40.0),
        1 => ((600.0, 12_000.0), 0.6, 20.0),
        2 => ((300.0, 8000.0), 0.5, 60.0),
        3 => ((1000.0, 8000.0), 0.01, 0.0),
        _ => ((100.0, 8000.0), 0.35, 80.0),
    };
    noise_bed(&mut out, rng, bed_hz.0, bed_hz.1, bed_gain);
    match variant % 5 {
        2 => {
            // Filling a glass: the air column above the water shortens, so its resonance rises.
            let f0 = uniform(rng, 400.0, 700.0);
            let mut band = Biquad::bandpass(f0, 4.0);
            let mut pink = PinkNoise::new();
            for (i, o) in out.iter_mut().enumerate() {
                let t = i as f32 / SR;
                if i % 64 == 0 {
                    band.retune(Biquad::bandpass(f0 * (1.0 + 1.5 * t / len), 4.0));
                }
                *o += 0.6 * band.process(pink.next(rng));
            }
        }
        3 => {
            // A dripping tap: drops every 0.25–0.45 s with a little jitter.
            let period = uniform(rng, 0.25, 0.45);
            let mut t = 0.02;
            while t < len - 0.1 {
                bubble(&mut out, t, uniform(rng, 900.0, 1400.0), 0.8, 0.03, 0.8);
                add_click(&mut out, rng, t, 0.6e-3, 1500.0, 10_000.0, 0.6);
                t += period * uniform(rng, 0.85, 1.15);
            }
        }
        4 => {
            // Boiling: steam hiss over the rumble, and bubbles bursting at the surface.
            let n = out.len();
            add_band_noise(&mut out, rng, 0, n, 2000.0, 9000.0, 0.15, |_| 1.0);
        }
        _ => {}
    }
    let count = (len * bubbles_per_s) as usize;
    for _ in 0..count {
        let at = uniform(rng, 0.0, len - 0.1);
        // Small bubbles are far more numerous than large ones: frequencies skew high.
        let f = 300.0 * (4000.0f32 / 300.0).powf(uniform(rng, 0.0, 1.0).sqrt());
        let d = uniform(rng, 0.004, 0.015);
        bubble(&mut out, at, f, 0.3, d, 0.25);
    }
    out
}

/// Rain: light, heavy, on a window and on a roof — a broadband hiss of distant drops (up to
/// 12 kHz) with near drops on top, each a broadband splash click; on a window the glass rings
/// briefly, on a roof the drops drum on its panels.
pub fn rain(variant: usize, rng: &mut ChaCha8Rng) -> Vec<f32> {
    let len = uniform(rng, 3.0, 6.0);
    let mut out = vec![0.0; samples(len)];
    let (bed_hz, drops_per_s, click_hz) = match variant % 4 {
        0 => ((800.0, 12_000.0), 60.0, (2000.0, 12_000.0)),
        1 => ((400.0, 10_000.0), 300.0, (1000.0, 10_000.0)),
        2 => ((1000.0, 12_000.0), 40.0, (2500.0, 14_000.0)),
        _ => ((200.0, 8000.0), 150.0, (500.0, 6000.0)),
    };
    noise_bed(&mut out, rng, bed_hz.0, bed_hz.1, 0.5);
    // Window glass or roof panels: one body driven by every drop.
    let body = match variant % 4 {
        2 => Some(random_modes(rng, 10, 1500.0, 8000.0, 200.0)),
        3 => Some(random_modes(rng, 12, 150.0, 2500.0, 30.0)),
        _ => None,
    };
    let mut excitation = vec![0.0; if body.is_some() { out.len() } else { 0 }];
    let count = (len * drops_per_s) as usize;
    for _ in 0..count {
        let at = uniform(rng, 0.0, len - 0.05);
        let gain = uniform(rng, 0.1, 0.6);
        let decay_s = uniform(rng, 0.3e-3, 1.0e-3);
        add_click(&mut out, rng, at, decay_s, click_hz.0, click_hz.1, gain);
        if body.is_some() {
            add_strike(&mut excitation, at, 0.3 * gain, 0.3e-3);
        }
    }
    if let Some(modes) = body {
        add_resonance(&mut out, &excitation, &modes, 1.0);
    }
    out
}
