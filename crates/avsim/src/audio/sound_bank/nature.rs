//! Water and rain: filtered noise textures with bubbles and drops.

use super::synth::*;
use rand_chacha::ChaCha8Rng;

/// A bubble or drop: a sine at `freq_hz` gliding up by `rise` (fraction) while decaying.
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

/// Band-passed noise bed at `centre_hz`, slowly amplitude-modulated.
fn noise_bed(out: &mut [f32], rng: &mut ChaCha8Rng, centre_hz: f32, q: f32, gain: f32) {
    let mod_hz = uniform(rng, 0.2, 0.8);
    let len = out.len();
    add_noise_burst(out, rng, 0, len, Biquad::bandpass(centre_hz, q), gain, move |t| {
        1.0 + 0.3 * (std::f32::consts::TAU * mod_hz * t).sin()
    });
}

/// Water: a stream, a running tap, a pouring glass, a dripping tap and a boiling kettle.
pub fn water(variant: usize, rng: &mut ChaCha8Rng) -> Vec<f32> {
    let len = uniform(rng, 3.0, 6.0);
    let mut out = vec![0.0; samples(len)];
    let (bed_hz, bubbles_per_s, drop) = match variant % 5 {
        0 => (uniform(rng, 600.0, 1200.0), 40.0, false),
        1 => (uniform(rng, 1500.0, 3000.0), 20.0, false),
        2 => (uniform(rng, 400.0, 800.0), 60.0, false),
        3 => (0.0, uniform(rng, 1.5, 3.0), true),
        _ => (uniform(rng, 200.0, 500.0), 80.0, false),
    };
    if bed_hz > 0.0 {
        noise_bed(&mut out, rng, bed_hz, 0.7, 0.5);
    }
    let count = (len * bubbles_per_s) as usize;
    for _ in 0..count {
        let at = uniform(rng, 0.0, len - 0.1);
        let f = if drop { uniform(rng, 900.0, 1400.0) } else { uniform(rng, 400.0, 3000.0) };
        let d = if drop { 0.03 } else { uniform(rng, 0.004, 0.015) };
        bubble(&mut out, at, f, if drop { 0.8 } else { 0.3 }, d, if drop { 0.8 } else { 0.2 });
    }
    out
}

/// Rain: light, heavy, on a window and on a roof — dense random drops over a noise bed.
pub fn rain(variant: usize, rng: &mut ChaCha8Rng) -> Vec<f32> {
    let len = uniform(rng, 3.0, 6.0);
    let mut out = vec![0.0; samples(len)];
    let (bed_hz, drops_per_s, click_hz) = match variant % 4 {
        0 => (3000.0, 60.0, 5000.0),
        1 => (1500.0, 300.0, 3000.0),
        2 => (4000.0, 40.0, 7000.0),
        _ => (800.0, 150.0, 1500.0),
    };
    noise_bed(&mut out, rng, bed_hz, 0.5, 0.4);
    let count = (len * drops_per_s) as usize;
    for _ in 0..count {
        let at = samples(uniform(rng, 0.0, len - 0.05));
        let gain = uniform(rng, 0.1, 0.6);
        let f = click_hz * uniform(rng, 0.7, 1.4);
        add_noise_burst(&mut out, rng, at, samples(0.01), Biquad::bandpass(f, 2.0), gain, |t| {
            attack_decay(t, 0.0003, 0.002)
        });
    }
    out
}
