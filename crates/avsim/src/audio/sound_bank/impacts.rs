//! Impact sounds: knocking, clock ticks, typing and footsteps.

use super::synth::*;
use rand_chacha::ChaCha8Rng;

/// One impact: a filtered noise click plus a decaying resonance at `freq_hz`.
fn hit(out: &mut [f32], rng: &mut ChaCha8Rng, at_s: f32, freq_hz: f32, click_hz: f32, decay_s: f32, gain: f32) {
    let start = samples(at_s);
    let len = samples(decay_s * 8.0);
    add_noise_burst(out, rng, start, samples(0.01), Biquad::bandpass(click_hz, 1.5), gain, |t| {
        attack_decay(t, 0.0005, 0.003)
    });
    let partials = [(1.0, 1.0), (1.58, 0.5), (2.31, 0.25)];
    add_tone(out, start, len, freq_hz, &partials, 0.6 * gain, |t| attack_decay(t, 0.0008, decay_s));
}

/// Knocking on a door or table: 2–5 knocks in one or two groups, wood or metal.
pub fn knocking(variant: usize, rng: &mut ChaCha8Rng) -> Vec<f32> {
    let len = uniform(rng, 2.0, 4.0);
    let mut out = vec![0.0; samples(len)];
    let (freq, click, decay) = match variant % 5 {
        0 | 3 => (uniform(rng, 120.0, 220.0), 900.0, 0.03),
        1 => (uniform(rng, 250.0, 400.0), 2500.0, 0.02),
        2 => (uniform(rng, 600.0, 900.0), 4000.0, 0.15),
        _ => (uniform(rng, 80.0, 120.0), 500.0, 0.05),
    };
    let knocks = 2 + variant % 4;
    let gap = uniform(rng, 0.12, 0.22);
    let groups = if variant % 2 == 0 { 1 } else { 2 };
    for g in 0..groups {
        for k in 0..knocks {
            let at = 0.05 + g as f32 * (len / 2.0) + k as f32 * gap;
            let gain = uniform(rng, 0.7, 1.0);
            let f = freq * uniform(rng, 0.95, 1.05);
            hit(&mut out, rng, at, f, click, decay, gain);
        }
    }
    out
}

/// Clocks: tick-tock at 1 or 2 Hz, a fast kitchen timer and a heavy grandfather clock.
pub fn clock(variant: usize, rng: &mut ChaCha8Rng) -> Vec<f32> {
    let (rate, len, freq, decay) = match variant % 4 {
        0 => (1.0, 4.0, uniform(rng, 2500.0, 3500.0), 0.004),
        1 => (2.0, 3.0, uniform(rng, 3000.0, 4500.0), 0.003),
        2 => (5.0, 2.0, uniform(rng, 4000.0, 6000.0), 0.002),
        _ => (1.0, 4.0, uniform(rng, 700.0, 1100.0), 0.02),
    };
    let mut out = vec![0.0; samples(len)];
    let ticks = (len * rate).round() as usize;
    for k in 0..ticks {
        let f = if k % 2 == 0 { freq } else { freq * 0.85 };
        hit(&mut out, rng, k as f32 / rate + 0.01, f, f * 1.3, decay, 1.0);
    }
    out
}

/// Typing on a keyboard: irregular key clicks (5–10 per second), with occasional space bar.
pub fn typing(variant: usize, rng: &mut ChaCha8Rng) -> Vec<f32> {
    let len = uniform(rng, 3.0, 5.0);
    let mut out = vec![0.0; samples(len)];
    let rate = uniform(rng, 5.0, 10.0);
    let click = [2500.0, 3500.0, 1800.0, 5000.0][variant % 4];
    let mut t = 0.05;
    while t < len - 0.1 {
        let space = uniform(rng, 0.0, 1.0) < 0.12;
        let (f, c) =
            if space { (uniform(rng, 300.0, 450.0), click * 0.5) } else { (uniform(rng, 900.0, 1600.0), click) };
        let gain = uniform(rng, 0.5, 1.0);
        let c = c * uniform(rng, 0.8, 1.2);
        hit(&mut out, rng, t, f, c, 0.006, gain);
        // Key release, softer and a little later.
        let release = t + uniform(rng, 0.05, 0.09);
        hit(&mut out, rng, release, f * 1.2, c * 1.3, 0.004, 0.3 * gain);
        t += -(1.0 - uniform(rng, 0.0, 0.999)).ln() / rate + 0.03;
    }
    out
}

/// Footsteps: heel–toe thuds at a walking pace on wood, tiles, carpet or hard shoes.
pub fn footsteps(variant: usize, rng: &mut ChaCha8Rng) -> Vec<f32> {
    let len = uniform(rng, 3.0, 5.0);
    let mut out = vec![0.0; samples(len)];
    let pace = uniform(rng, 1.6, 2.2);
    let (freq, click, decay) = match variant % 4 {
        0 => (uniform(rng, 90.0, 140.0), 700.0, 0.04),
        1 => (uniform(rng, 200.0, 300.0), 3000.0, 0.02),
        2 => (uniform(rng, 60.0, 90.0), 300.0, 0.05),
        _ => (uniform(rng, 150.0, 250.0), 5000.0, 0.015),
    };
    let steps = (len * pace) as usize;
    for k in 0..steps {
        let at = 0.02 + k as f32 / pace + uniform(rng, -0.02, 0.02);
        let gain = uniform(rng, 0.7, 1.0);
        hit(&mut out, rng, at.max(0.0), freq, click, decay, gain);
        hit(&mut out, rng, at.max(0.0) + 0.07, freq * 1.3, click * 1.5, decay * 0.6, 0.5 * gain);
    }
    out
}
