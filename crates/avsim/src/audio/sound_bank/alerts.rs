//! Alert sounds: telephone rings, alarms, sirens, doorbells and beeps.

use super::synth::*;
use rand_chacha::ChaCha8Rng;

/// Telephone rings. Variant 0 is the `telephone` of the heard setting: a North-American ring
/// (440 + 480 Hz, 2 s on, 1 s off). Others: UK double ring, electronic warble, bell ringer,
/// digital trill.
pub fn telephone(variant: usize, rng: &mut ChaCha8Rng) -> Vec<f32> {
    match variant % 5 {
        0 => {
            let mut out = vec![0.0; samples(3.0)];
            add_tone(&mut out, 0, samples(2.0), 440.0, &[(1.0, 1.0)], 0.5, |t| gate(t, 2.0, 0.01));
            add_tone(&mut out, 0, samples(2.0), 480.0, &[(1.0, 1.0)], 0.5, |t| gate(t, 2.0, 0.01));
            out
        }
        1 => {
            let mut out = vec![0.0; samples(3.0)];
            let f = uniform(rng, 395.0, 405.0);
            for start in [0.0, 0.6] {
                let s = samples(start);
                add_tone(&mut out, s, samples(0.4), f, &[(1.0, 1.0)], 0.5, |t| gate(t, 0.4, 0.01));
                add_tone(&mut out, s, samples(0.4), f + 50.0, &[(1.0, 1.0)], 0.5, |t| gate(t, 0.4, 0.01));
            }
            out
        }
        2 => {
            let len = uniform(rng, 2.5, 4.0);
            let (lo, hi) = (uniform(rng, 900.0, 1100.0), uniform(rng, 1250.0, 1450.0));
            let rate = uniform(rng, 12.0, 20.0);
            let mut out = vec![0.0; samples(len)];
            let on = len * 0.6;
            add_sweep(
                &mut out,
                0,
                samples(on),
                &odd_harmonics(4),
                0.5,
                move |t| if (t * rate).fract() < 0.5 { lo } else { hi },
                move |t| gate(t, on, 0.01),
            );
            out
        }
        3 => {
            // Electromechanical bell: a clapper strikes ~20 times a second.
            let len = uniform(rng, 2.0, 3.0);
            let mut out = vec![0.0; samples(len + 1.0)];
            let f = uniform(rng, 1800.0, 2300.0);
            let partials = [(1.0, 1.0), (2.76, 0.5), (5.4, 0.25), (8.93, 0.12)];
            let strikes = (len * 20.0) as usize;
            for k in 0..strikes {
                let s = samples(k as f32 / 20.0);
                add_tone(&mut out, s, samples(0.4), f, &partials, 0.3, |t| attack_decay(t, 0.001, 0.08));
            }
            out
        }
        _ => {
            let mut out = vec![0.0; samples(4.0)];
            let f = uniform(rng, 1400.0, 2000.0);
            for burst in 0..2 {
                for k in 0..8 {
                    let s = samples(burst as f32 * 1.0 + k as f32 * 0.06);
                    let fk = if k % 2 == 0 { f } else { f * 1.25 };
                    add_tone(&mut out, s, samples(0.05), fk, &harmonics(3, 1.5), 0.5, |t| gate(t, 0.05, 0.005));
                }
            }
            out
        }
    }
}

/// Alarms: clock-radio beeps, smoke-alarm chirps, buzzers, rising tones and a fire bell.
pub fn alarm(variant: usize, rng: &mut ChaCha8Rng) -> Vec<f32> {
    let len = uniform(rng, 2.0, 4.0);
    let mut out = vec![0.0; samples(len)];
    match variant % 5 {
        0 => {
            let f = uniform(rng, 2000.0, 3000.0);
            let mut t = 0.0;
            while t + 0.1 < len {
                for k in 0..4 {
                    let s = samples(t + k as f32 * 0.12);
                    add_tone(&mut out, s, samples(0.07), f, &odd_harmonics(3), 0.4, |u| gate(u, 0.07, 0.003));
                }
                t += 1.0;
            }
        }
        1 => {
            let f = uniform(rng, 3000.0, 3400.0);
            let mut t = 0.0;
            while t + 0.5 < len {
                add_tone(&mut out, samples(t), samples(0.5), f, &[(1.0, 1.0), (2.0, 0.2)], 0.5, |u| gate(u, 0.5, 0.01));
                t += 1.0;
            }
        }
        2 => {
            let f = uniform(rng, 90.0, 130.0);
            let on = len * 0.8;
            add_tone(&mut out, 0, samples(on), f, &odd_harmonics(40), 0.3, |u| gate(u, on, 0.02));
        }
        3 => {
            let (f0, f1) = (uniform(rng, 500.0, 800.0), uniform(rng, 1500.0, 2500.0));
            let period = uniform(rng, 0.4, 0.8);
            add_sweep(
                &mut out,
                0,
                samples(len),
                &harmonics(5, 1.2),
                0.4,
                move |t| f0 + (f1 - f0) * (t / period).fract(),
                |u| gate(u, len, 0.02),
            );
        }
        _ => {
            // Fire bell: a hammer at ~15 Hz on a bell.
            let f = uniform(rng, 600.0, 900.0);
            let partials = [(1.0, 1.0), (2.0, 0.6), (3.01, 0.4), (4.2, 0.2)];
            let mut t = 0.0;
            while t < len - 0.1 {
                add_tone(&mut out, samples(t), samples(0.3), f, &partials, 0.3, |u| attack_decay(u, 0.001, 0.1));
                t += 1.0 / 15.0;
            }
        }
    }
    out
}

/// Sirens: wail, yelp, hi-lo, European two-tone and a slow air-raid sweep.
pub fn siren(variant: usize, rng: &mut ChaCha8Rng) -> Vec<f32> {
    let len = uniform(rng, 3.0, 6.0);
    let mut out = vec![0.0; samples(len)];
    let partials = harmonics(6, 1.3);
    let (lo, hi) = (uniform(rng, 500.0, 700.0), uniform(rng, 1200.0, 1600.0));
    let tri = |x: f32| 1.0 - (2.0 * x.fract() - 1.0).abs();
    match variant % 5 {
        0 => {
            let period = len / uniform(rng, 1.0, 2.0).round();
            add_sweep(&mut out, 0, samples(len), &partials, 0.4, move |t| lo + (hi - lo) * tri(t / period), |_| 1.0);
        }
        1 => {
            let period = uniform(rng, 0.2, 0.35);
            add_sweep(&mut out, 0, samples(len), &partials, 0.4, move |t| lo + (hi - lo) * tri(t / period), |_| 1.0);
        }
        2 => {
            let period = uniform(rng, 0.9, 1.3);
            add_sweep(
                &mut out,
                0,
                samples(len),
                &partials,
                0.4,
                move |t| if (t / period).fract() < 0.5 { hi * 0.8 } else { lo },
                |_| 1.0,
            );
        }
        3 => {
            let f = uniform(rng, 420.0, 470.0);
            add_sweep(
                &mut out,
                0,
                samples(len),
                &partials,
                0.4,
                move |t| if (t / 1.2).fract() < 0.5 { f } else { f * 1.333 },
                |_| 1.0,
            );
        }
        _ => {
            add_sweep(&mut out, 0, samples(len), &partials, 0.4, move |t| 200.0 + (hi - 200.0) * tri(t / len), |_| 1.0);
        }
    }
    out
}

/// Doorbells: ding-dong, ding-dong-ding, Westminster chime, electric buzzer, single ding.
pub fn doorbell(variant: usize, rng: &mut ChaCha8Rng) -> Vec<f32> {
    let base = uniform(rng, 500.0, 800.0);
    let partials = [(1.0, 1.0), (2.0, 0.3), (3.0, 0.12), (4.07, 0.05)];
    let notes: Vec<(f32, f32)> = match variant % 5 {
        0 => vec![(0.0, 1.26), (0.6, 1.0)],
        1 => vec![(0.0, 1.0), (0.45, 1.26), (0.9, 1.5)],
        2 => vec![(0.0, 1.26), (0.5, 1.12), (1.0, 1.0), (1.5, 0.75), (2.4, 0.75), (2.9, 1.12), (3.4, 1.26), (3.9, 1.0)],
        3 => {
            let len = uniform(rng, 1.0, 2.0);
            let mut out = vec![0.0; samples(len + 0.5)];
            add_tone(&mut out, 0, samples(len), uniform(rng, 100.0, 150.0), &odd_harmonics(30), 0.3, |t| {
                gate(t, len, 0.01)
            });
            return out;
        }
        _ => vec![(0.0, 1.0)],
    };
    let end = notes.last().map_or(0.0, |n| n.0) + 2.0;
    let mut out = vec![0.0; samples(end)];
    for (at, ratio) in notes {
        add_tone(&mut out, samples(at), samples(2.0), base * ratio, &partials, 0.4, |t| attack_decay(t, 0.002, 0.6));
    }
    out
}

/// Beeps: microwave, reversing truck, heart monitor, keypad tones and a countdown timer.
pub fn beeps(variant: usize, rng: &mut ChaCha8Rng) -> Vec<f32> {
    let f = uniform(rng, 800.0, 2500.0);
    let (on, period, len) = match variant % 5 {
        0 => (0.25, 0.5, 2.0),
        1 => (0.5, 1.0, 3.0),
        2 => (0.12, uniform(rng, 0.7, 1.0), 3.0),
        3 => (0.08, 0.18, 2.0),
        _ => (0.1, 1.0, 4.0),
    };
    let mut out = vec![0.0; samples(len)];
    let mut t = 0.0;
    let mut k = 0;
    while t + on < len {
        let fk = if variant % 5 == 3 { f * [1.0, 1.19, 1.33, 1.5, 1.26][k % 5] } else { f };
        add_tone(&mut out, samples(t), samples(on), fk, &[(1.0, 1.0), (3.0, 0.05)], 0.5, move |u| gate(u, on, 0.004));
        t += period;
        k += 1;
    }
    out
}
