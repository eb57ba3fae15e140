//! Machines: fans, engines and vacuum cleaners — tonal components (blade passing, firing, motor
//! whine) over broadband aerodynamic, combustion and mechanical noise. Recorded machines owe
//! their low end to the tones and their highs to the noise, which reaches several kHz: an engine
//! heard from a few metres is not a 100-Hz hum.

use super::synth::*;
use rand_chacha::ChaCha8Rng;
use std::f32::consts::TAU;

/// Adds pink noise band-limited to `[lo_hz, hi_hz]` over all of `out`, times `gain · env(t)`:
/// the aerodynamic noise of air pushed by blades, or exhaust and combustion noise.
fn flow_noise(out: &mut [f32], rng: &mut ChaCha8Rng, lo_hz: f32, hi_hz: f32, gain: f32, env: impl Fn(f32) -> f32) {
    let (mut hp, mut lp) = (Biquad::highpass(lo_hz, 0.707), Biquad::lowpass(hi_hz, 0.707));
    let mut pink = PinkNoise::new();
    for (i, o) in out.iter_mut().enumerate() {
        *o += gain * env(i as f32 / SR) * lp.process(hp.process(pink.next(rng)));
    }
}

/// Fans: a desk fan, a ceiling fan (its slow blades swish the noise at 8–15 Hz), a computer fan
/// (a 200–400 Hz blade tone and a motor whine) and an air conditioner (compressor hum):
/// blade-pass harmonics over pink flow noise reaching 4–10 kHz.
pub fn fan(variant: usize, rng: &mut ChaCha8Rng) -> Vec<f32> {
    let len = uniform(rng, 3.0, 5.0);
    let n = samples(len);
    let mut out = vec![0.0; n];
    let wobble = uniform(rng, 0.5, 2.0);
    let wobble_env = move |t: f32| 1.0 + 0.2 * (TAU * wobble * t).sin();
    match variant % 4 {
        0 => {
            flow_noise(&mut out, rng, 60.0, 6000.0, 1.0, |_| 1.0);
            let blade_hz = uniform(rng, 60.0, 100.0);
            add_harmonic_sweep(&mut out, 0, n, &harmonic_amps(12, 1.5), 0.12, move |_| blade_hz, wobble_env);
        }
        1 => {
            let blade_hz = uniform(rng, 8.0, 15.0);
            flow_noise(&mut out, rng, 50.0, 4000.0, 1.0, move |t| 1.0 + 0.4 * (TAU * blade_hz * t).sin());
            add_harmonic_sweep(&mut out, 0, n, &harmonic_amps(6, 1.0), 0.02, |_| 100.0, |_| 1.0);
        }
        2 => {
            flow_noise(&mut out, rng, 150.0, 10_000.0, 1.0, |_| 1.0);
            let blade_hz = uniform(rng, 200.0, 400.0);
            add_harmonic_sweep(&mut out, 0, n, &harmonic_amps(10, 1.3), 0.1, move |_| blade_hz, wobble_env);
            let whine = uniform(rng, 2000.0, 4000.0);
            add_tone(&mut out, 0, n, whine, &[(1.0, 1.0)], 0.01, |_| 1.0);
        }
        _ => {
            flow_noise(&mut out, rng, 60.0, 5000.0, 1.0, |_| 1.0);
            let hum = uniform(rng, 100.0, 150.0);
            add_harmonic_sweep(&mut out, 0, n, &harmonic_amps(20, 1.2), 0.1, move |_| hum, wobble_env);
        }
    }
    out
}

/// Engines: an idling car, a revving car, a motorbike, a truck diesel and a lawn mower. The
/// exhaust's firing pulses (a harmonic series at the firing rate, 15–70 Hz) carry the low end;
/// combustion and exhaust noise pulsing with each firing (pink, 150 Hz – 9 kHz), valve-train
/// ticking (clicks to 10 kHz) and, for the diesel, combustion knock (sharp clicks at every firing)
/// carry the highs; the mower adds its blade's whoosh.
pub fn engine(variant: usize, rng: &mut ChaCha8Rng) -> Vec<f32> {
    let len = uniform(rng, 3.0, 6.0);
    let n = samples(len);
    let mut out = vec![0.0; n];
    let v = variant % 5;
    let (idle_hz, rev) = match v {
        0 => (uniform(rng, 25.0, 35.0), 0.0),
        1 => (uniform(rng, 30.0, 40.0), 1.5),
        2 => (uniform(rng, 45.0, 70.0), 0.5),
        3 => (uniform(rng, 15.0, 22.0), 0.0),
        _ => (uniform(rng, 50.0, 60.0), 0.0),
    };
    let rev_rate = 1.0 / len;
    let firing = move |t: f32| idle_hz * (1.0 + rev * (std::f32::consts::PI * t * rev_rate).sin().powi(2));
    // Firing times (one per cycle of the firing rate) and the phase within the cycle.
    let mut phase = vec![0.0f32; n];
    let mut firings = Vec::new();
    let mut p = 0.0f32;
    for (i, ph) in phase.iter_mut().enumerate() {
        *ph = p;
        p += firing(i as f32 / SR) / SR;
        if p >= 1.0 {
            p -= 1.0;
            firings.push(i as f32 / SR);
        }
    }
    // Rasp: motorbikes and mowers are single- or twin-cylinder engines with barely muffled
    // exhausts, so their pulses are sharper (flatter harmonics) and noisier.
    let (tilt, noise_gain) = if v == 2 || v == 4 { (0.6, 1.2) } else { (0.9, 1.2) };
    add_harmonic_sweep(&mut out, 0, n, &harmonic_amps(200, tilt), 0.3, firing, |_| 1.0);
    let pulse = |ph: f32| 0.3 + 0.7 * (0.5 + 0.5 * (TAU * ph).cos()).powi(4);
    {
        let (mut hp, mut lp) = (Biquad::highpass(150.0, 0.707), Biquad::lowpass(9000.0, 0.707));
        let mut pink = PinkNoise::new();
        for (o, &ph) in out.iter_mut().zip(&phase) {
            *o += noise_gain * pulse(ph) * lp.process(hp.process(pink.next(rng)));
        }
    }
    // Valve train: two ticks per firing.
    for &at in &firings {
        for dt in [0.0, 0.5 / firing(at)] {
            let gain = uniform(rng, 0.1, 0.25);
            add_click(&mut out, rng, at + dt, 0.3e-3, 2000.0, 10_000.0, gain);
        }
        if v == 3 {
            let knock = uniform(rng, 0.4, 0.6);
            add_click(&mut out, rng, at, 1.0e-3, 800.0, 6000.0, knock);
        }
    }
    if v == 4 {
        flow_noise(&mut out, rng, 800.0, 7000.0, 0.3, |_| 1.0);
    }
    // A few metres of air and a body shell: a gentle roll-off above 10 kHz.
    Biquad::lowpass(10_000.0, 0.707).run(&mut out);
    out
}

/// Vacuum cleaners and hair dryers: loud broadband noise (high-passed at 300–1200 Hz) with a motor
/// whine, rolled off above 4.5–9 kHz.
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
