//! Machines: fans, engines and vacuum cleaners — tonal components over shaped noise.

use super::synth::*;
use rand_chacha::ChaCha8Rng;

/// Low-passed noise filling `out`, times `gain`.
fn rumble(out: &mut [f32], rng: &mut ChaCha8Rng, cutoff_hz: f32, gain: f32) {
    let len = out.len();
    add_noise_burst(out, rng, 0, len, Biquad::lowpass(cutoff_hz, 0.707), gain, |_| 1.0);
}

/// Fans: desk fan, ceiling fan, computer fan and an air conditioner (blade-pass tone + noise).
pub fn fan(variant: usize, rng: &mut ChaCha8Rng) -> Vec<f32> {
    let len = uniform(rng, 3.0, 5.0);
    let mut out = vec![0.0; samples(len)];
    let (blade_hz, noise_hz, tone_gain) = match variant % 4 {
        0 => (uniform(rng, 60.0, 100.0), 2000.0, 0.3),
        1 => (uniform(rng, 8.0, 15.0), 800.0, 0.1),
        2 => (uniform(rng, 200.0, 400.0), 6000.0, 0.2),
        _ => (uniform(rng, 100.0, 150.0), 1200.0, 0.25),
    };
    rumble(&mut out, rng, noise_hz, 1.0);
    let wobble = uniform(rng, 0.5, 2.0);
    add_tone(&mut out, 0, samples(len), blade_hz.max(30.0), &harmonics(8, 1.5), tone_gain, move |t| {
        1.0 + 0.2 * (std::f32::consts::TAU * wobble * t).sin()
    });
    out
}

/// Engines: idling car, revving car, motorbike, truck diesel and a lawn mower (firing pulses).
pub fn engine(variant: usize, rng: &mut ChaCha8Rng) -> Vec<f32> {
    let len = uniform(rng, 3.0, 6.0);
    let mut out = vec![0.0; samples(len)];
    let (idle_hz, rev) = match variant % 5 {
        0 => (uniform(rng, 25.0, 35.0), 0.0),
        1 => (uniform(rng, 30.0, 40.0), 1.5),
        2 => (uniform(rng, 45.0, 70.0), 0.5),
        3 => (uniform(rng, 15.0, 22.0), 0.0),
        _ => (uniform(rng, 50.0, 60.0), 0.0),
    };
    let rev_rate = 1.0 / len;
    let firing = move |t: f32| idle_hz * (1.0 + rev * (std::f32::consts::PI * t * rev_rate).sin().powi(2));
    add_sweep(&mut out, 0, samples(len), &harmonics(40, 0.9), 0.3, firing, |_| 1.0);
    rumble(&mut out, rng, 400.0, 0.6);
    Biquad::lowpass(2500.0, 0.9).run(&mut out);
    out
}

/// Vacuum cleaners and hair dryers: loud broadband noise with a motor whine.
pub fn vacuum(variant: usize, rng: &mut ChaCha8Rng) -> Vec<f32> {
    let len = uniform(rng, 3.0, 5.0);
    let mut out = vec![0.0; samples(len)];
    let whine = uniform(rng, 500.0, 1500.0) * [1.0, 1.3, 0.7, 1.8][variant % 4];
    let len_n = out.len();
    add_noise_burst(&mut out, rng, 0, len_n, Biquad::highpass(300.0 + 300.0 * variant as f32, 0.707), 1.0, |_| 1.0);
    add_tone(&mut out, 0, samples(len), whine, &harmonics(6, 1.2), 0.3, |_| 1.0);
    Biquad::lowpass(9000.0 - 1500.0 * (variant % 4) as f32, 0.707).run(&mut out);
    out
}
