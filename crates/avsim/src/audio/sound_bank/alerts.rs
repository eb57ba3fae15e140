//! Alert sounds: telephone rings, alarms, sirens, doorbells and beeps — bells struck by clappers
//! (modal synthesis), piezo sounders and horn loudspeakers driven with square-like waveforms
//! (band-limited harmonic series to 18 kHz), as the real devices are. None is a pure tone: real
//! alerts are built to be heard, and their energy reaches well above 2 kHz.

use super::modal::{add_resonance, add_strike, click_gain, tuned_modes, BAR_RATIOS, SHELL_RATIOS};
use super::synth::*;
use rand_chacha::ChaCha8Rng;

/// Amplitudes of a gong's shell modes ([`SHELL_RATIOS`]) under a hard steel clapper: the
/// second and third partials ring louder than the first, which is what makes a bell sound
/// bright (their decays shorten as `ratio^−0.6`).
const GONG_AMPS: [f32; 6] = [1.0, 1.3, 1.2, 0.9, 0.6, 0.4];
/// Share of a clapper strike's energy in its click.
const CLAPPER_CLICK_SHARE: f32 = 0.15;
/// Contact time of a steel clapper on a steel gong, seconds (excites modes flat to ~6 kHz).
const CLAPPER_CONTACT_S: f32 = 0.08e-3;

/// Adds a bell ringer: a clapper swinging at `clapper_hz` strikes each of `gongs` (fundamentals,
/// Hz) once per swing, the gongs in turn, during each `(start_s, len_s)` burst. Strikes jitter by
/// ±1.5 ms and vary in strength (a real clapper rattles), so the gongs ring incoherently rather
/// than as a clean 20-Hz line spectrum; each strike also radiates a broadband click. The gongs
/// ring on (fundamental decay `decay_s`) through the pauses between bursts.
fn bell_ringer(
    out: &mut [f32],
    rng: &mut ChaCha8Rng,
    gongs: &[f32],
    clapper_hz: f32,
    bursts: &[(f32, f32)],
    decay_s: f32,
) {
    for (g, &f0) in gongs.iter().enumerate() {
        let mut excitation = vec![0.0; out.len()];
        let modes = tuned_modes(f0, &SHELL_RATIOS, &GONG_AMPS, decay_s, 0.6, 0.004);
        let click = click_gain(&modes, CLAPPER_CONTACT_S, 0.25e-3, CLAPPER_CLICK_SHARE);
        for &(start_s, len_s) in bursts {
            let strikes = (len_s * clapper_hz).round() as usize;
            for k in 0..strikes {
                let at =
                    start_s + (k as f32 + g as f32 / gongs.len() as f32) / clapper_hz + uniform(rng, -1.5e-3, 1.5e-3);
                let strength = uniform(rng, 0.7, 1.0);
                add_strike(&mut excitation, at, strength, CLAPPER_CONTACT_S);
                add_click(out, rng, at, 0.25e-3, 1500.0, 16_000.0, click * strength);
            }
        }
        add_resonance(out, &excitation, &modes, 1.0);
    }
}

/// Adds a square-like electronic tone (odd harmonics `1/k`, even ones at a tenth: a driver is
/// never perfectly symmetric) at `freq(t)`, `gain · env(t)`, from `start` for `len` samples.
fn add_square(
    out: &mut [f32],
    start: usize,
    len: usize,
    gain: f32,
    freq: impl Fn(f32) -> f32,
    env: impl Fn(f32) -> f32,
) {
    let amps: Vec<f32> = (1..=200).map(|k| if k % 2 == 1 { 1.0 / k as f32 } else { 0.1 / k as f32 }).collect();
    add_harmonic_sweep(out, start, len, &amps, gain, freq, env);
}

/// Adds an electric buzzer: an armature hammering at `freq_hz` (a pulse-like harmonic series,
/// amplitudes `k^−0.6`) plus the rattle of its contacts (noise bursts at every stroke), through
/// the housing's resonance at `resonance_hz`.
fn add_buzzer(out: &mut [f32], rng: &mut ChaCha8Rng, len_s: f32, freq_hz: f32, resonance_hz: f32) {
    let mut buzz = vec![0.0; out.len()];
    let n = samples(len_s);
    add_harmonic_sweep(&mut buzz, 0, n, &harmonic_amps(200, 0.6), 0.2, |_| freq_hz, |t| gate(t, len_s, 0.01));
    add_band_noise(&mut buzz, rng, 0, n, 1000.0, 12_000.0, 0.5, |t| {
        gate(t, len_s, 0.01) * (0.5 + 0.5 * (std::f32::consts::TAU * freq_hz * t).cos()).powi(6)
    });
    Biquad::peaking(resonance_hz, 1.5, 9.0).run(&mut buzz);
    out.iter_mut().zip(buzz).for_each(|(o, b)| *o += b);
}

/// Telephone rings. Variant 0 is the `telephone` of the heard setting: an electromechanical
/// twin-gong bell ringer (gongs at 1150 and 1420 Hz with inharmonic shell partials up to 18 kHz
/// — 2.8×, 5.4×, 8.8× … —, a clapper at 20 Hz striking each gong in turn, every strike with a
/// broadband click; half its energy lies above 2 kHz), North-American cadence shortened
/// to 2 s of ringing then 0.5 s of the gongs ringing on, so that every heard second holds
/// ringing. Others: a UK double ring on a twin-gong bell (25-Hz clapper), an electronic warble
/// (piezo square wave), a single-gong extension bell, and a marimba ringtone from a phone's
/// loudspeaker.
pub fn telephone(variant: usize, rng: &mut ChaCha8Rng) -> Vec<f32> {
    match variant % 5 {
        0 => {
            let mut out = vec![0.0; samples(2.5)];
            bell_ringer(&mut out, rng, &[1150.0, 1420.0], 20.0, &[(0.0, 2.0)], 0.7);
            out
        }
        1 => {
            let mut out = vec![0.0; samples(1.6)];
            let f = uniform(rng, 950.0, 1050.0);
            bell_ringer(&mut out, rng, &[f, 1.22 * f], 25.0, &[(0.0, 0.4), (0.6, 0.4)], 0.6);
            out
        }
        2 => {
            let len = uniform(rng, 2.0, 2.8);
            let (lo, hi) = (uniform(rng, 900.0, 1100.0), uniform(rng, 1250.0, 1450.0));
            let rate = uniform(rng, 12.0, 20.0);
            let mut out = vec![0.0; samples(len)];
            let on = len - 0.5;
            add_square(
                &mut out,
                0,
                samples(on),
                0.5,
                move |t| if (t * rate).fract() < 0.5 { lo } else { hi },
                move |t| gate(t, on, 0.01),
            );
            // The piezo disc's resonance.
            Biquad::peaking(3200.0, 1.5, 8.0).run(&mut out);
            out
        }
        3 => {
            let len = uniform(rng, 2.0, 3.0);
            let mut out = vec![0.0; samples(len + 0.4)];
            let f = uniform(rng, 1800.0, 2300.0);
            bell_ringer(&mut out, rng, &[f], 20.0, &[(0.0, len)], 0.5);
            out
        }
        _ => {
            // Marimba bars are tuned so that their second and third partials sit at 4× and 10×.
            let mut out = vec![0.0; samples(2.0)];
            let root = uniform(rng, 520.0, 700.0);
            let melody = [0, 7, 12, 7, 4, 7, 12, 16];
            let mut excitation = vec![0.0; out.len()];
            for phrase in 0..2 {
                for (k, &semis) in melody.iter().enumerate() {
                    let at = phrase as f32 + k as f32 * 0.11;
                    let f = root * 2f32.powf(semis as f32 / 12.0);
                    let modes = tuned_modes(f, &[1.0, 4.0, 10.0], &[1.0, 0.8, 0.5], 0.35, 0.7, 0.002);
                    excitation.iter_mut().for_each(|e| *e = 0.0);
                    add_strike(&mut excitation, at, 1.0, 0.2e-3);
                    add_resonance(&mut out, &excitation, &modes, 1.0);
                    let click = click_gain(&modes, 0.2e-3, 0.5e-3, 0.15);
                    add_click(&mut out, rng, at, 0.5e-3, 2000.0, 12_000.0, click);
                }
            }
            // A phone's small loudspeaker: nothing below ~300 Hz.
            Biquad::highpass(300.0, 0.707).run(&mut out);
            out
        }
    }
}

/// Alarms: clock-radio beeps (square wave from a piezo), a smoke alarm's 3.2-kHz piezo horn, an
/// electric buzzer, a rising electronic tone and a fire bell (a clapper at 15 Hz on a large
/// gong).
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
                    add_square(&mut out, s, samples(0.07), 0.4, |_| f, |u| gate(u, 0.07, 0.003));
                }
                t += 1.0;
            }
        }
        1 => {
            // A piezo horn driven hard: strong low harmonics.
            let f = uniform(rng, 3000.0, 3400.0);
            let amps = [1.0, 0.35, 0.3, 0.12, 0.1];
            let mut t = 0.0;
            while t + 0.5 < len {
                add_harmonic_sweep(&mut out, samples(t), samples(0.5), &amps, 0.5, |_| f, |u| gate(u, 0.5, 0.01));
                t += 1.0;
            }
        }
        2 => {
            let f = uniform(rng, 90.0, 130.0);
            let resonance_hz = uniform(rng, 1500.0, 2500.0);
            add_buzzer(&mut out, rng, len - 0.4, f, resonance_hz);
        }
        3 => {
            let (f0, f1) = (uniform(rng, 500.0, 800.0), uniform(rng, 1500.0, 2500.0));
            let period = uniform(rng, 0.4, 0.8);
            add_square(
                &mut out,
                0,
                samples(len),
                0.4,
                move |t| f0 + (f1 - f0) * (t / period).fract(),
                |u| gate(u, len, 0.02),
            );
        }
        _ => {
            let f = uniform(rng, 700.0, 1000.0);
            bell_ringer(&mut out, rng, &[f], 15.0, &[(0.0, len - 0.1)], 1.0);
        }
    }
    out
}

/// Sirens through a horn loudspeaker (square-like drive; the horn passes 350 Hz – 7 kHz and
/// peaks at 2.5 kHz): wail, yelp, hi-lo, a European two-tone (brassy, harmonics `k^−0.7`) and
/// a slow mechanical air-raid sweep (rotor-chopped air: harmonics plus wind noise).
pub fn siren(variant: usize, rng: &mut ChaCha8Rng) -> Vec<f32> {
    let len = uniform(rng, 3.0, 6.0);
    let n = samples(len);
    let mut out = vec![0.0; n];
    let (lo, hi) = (uniform(rng, 500.0, 700.0), uniform(rng, 1200.0, 1600.0));
    let tri = |x: f32| 1.0 - (2.0 * x.fract() - 1.0).abs();
    match variant % 5 {
        0 => {
            let period = len / uniform(rng, 1.0, 2.0).round();
            add_square(&mut out, 0, n, 0.4, move |t| lo + (hi - lo) * tri(t / period), |_| 1.0);
        }
        1 => {
            let period = uniform(rng, 0.2, 0.35);
            add_square(&mut out, 0, n, 0.4, move |t| lo + (hi - lo) * tri(t / period), |_| 1.0);
        }
        2 => {
            let period = uniform(rng, 0.9, 1.3);
            add_square(&mut out, 0, n, 0.4, move |t| if (t / period).fract() < 0.5 { hi * 0.8 } else { lo }, |_| 1.0);
        }
        3 => {
            let f = uniform(rng, 420.0, 470.0);
            let amps = harmonic_amps(200, 0.7);
            add_harmonic_sweep(
                &mut out,
                0,
                n,
                &amps,
                0.3,
                move |t| if (t / 1.2).fract() < 0.5 { f } else { f * 1.333 },
                |_| 1.0,
            );
        }
        _ => {
            let sweep = move |t: f32| 200.0 + (hi - 200.0) * tri(t / len);
            add_harmonic_sweep(&mut out, 0, n, &harmonic_amps(200, 1.0), 0.4, sweep, |_| 1.0);
            add_band_noise(&mut out, rng, 0, n, 400.0, 6000.0, 0.3, move |t| sweep(t) / hi);
        }
    }
    // The horn: 350 Hz – 7 kHz, loudest around 2.5 kHz.
    Biquad::highpass(350.0, 0.707).run(&mut out);
    Biquad::peaking(2500.0, 0.7, 7.0).run(&mut out);
    Biquad::lowpass(7000.0, 0.707).run(&mut out);
    out
}

/// Doorbells: ding-dong, ding-dong-ding and the Westminster chime on tone bars struck by a
/// solenoid's plunger (free–free bar partials up to ~9 kHz, a click at each strike), an electric
/// buzzer, and a single ding.
pub fn doorbell(variant: usize, rng: &mut ChaCha8Rng) -> Vec<f32> {
    let base = uniform(rng, 500.0, 800.0);
    let notes: Vec<(f32, f32)> = match variant % 5 {
        0 => vec![(0.0, 1.26), (0.6, 1.0)],
        1 => vec![(0.0, 1.0), (0.45, 1.26), (0.9, 1.5)],
        2 => vec![(0.0, 1.26), (0.5, 1.12), (1.0, 1.0), (1.5, 0.75), (2.4, 0.75), (2.9, 1.12), (3.4, 1.26), (3.9, 1.0)],
        3 => {
            let len = uniform(rng, 1.0, 2.0);
            let mut out = vec![0.0; samples(len + 0.5)];
            let f = uniform(rng, 100.0, 150.0);
            let resonance_hz = uniform(rng, 1200.0, 2000.0);
            add_buzzer(&mut out, rng, len, f, resonance_hz);
            return out;
        }
        _ => vec![(0.0, 1.0)],
    };
    let end = notes.last().map_or(0.0, |n| n.0) + 2.0;
    let mut out = vec![0.0; samples(end)];
    let mut excitation = vec![0.0; out.len()];
    for (at, ratio) in notes {
        let modes = tuned_modes(base * ratio, &BAR_RATIOS, &[1.0, 0.9, 0.7, 0.45, 0.25], 0.9, 0.6, 0.002);
        excitation.iter_mut().for_each(|e| *e = 0.0);
        add_strike(&mut excitation, at, 1.0, 0.2e-3);
        add_resonance(&mut out, &excitation, &modes, 1.0);
        let click = click_gain(&modes, 0.2e-3, 0.4e-3, 0.1);
        add_click(&mut out, rng, at, 0.4e-3, 1000.0, 10_000.0, click);
    }
    out
}

/// Beeps: a microwave's piezo, a reversing truck's harsh square-wave beeper, a heart monitor's
/// near-sine tone from a small loudspeaker, keypad presses (DTMF pairs plus the key's click) and
/// a countdown timer's 3–4 kHz piezo.
pub fn beeps(variant: usize, rng: &mut ChaCha8Rng) -> Vec<f32> {
    let v = variant % 5;
    let f = match v {
        0 => uniform(rng, 2000.0, 2600.0),
        1 => uniform(rng, 1000.0, 1250.0),
        2 => uniform(rng, 900.0, 1100.0),
        3 => 0.0,
        _ => uniform(rng, 3000.0, 4000.0),
    };
    let (on, period, len) = match v {
        0 => (0.25, 0.5, 2.0),
        1 => (0.5, 1.0, 3.0),
        2 => (0.12, uniform(rng, 0.5, 0.65), 3.0),
        3 => (0.08, 0.18, 2.0),
        _ => (0.1, 0.5, 4.0),
    };
    // A whole number of periods, so the loop keeps the rhythm.
    let len = ((len / period).round().max(1.0) * period).max(1.0);
    let mut out = vec![0.0; samples(len)];
    let mut t = 0.0;
    let mut k = 0;
    while t + on <= len {
        let (s, n) = (samples(t), samples(on));
        let env = move |u: f32| gate(u, on, 0.004);
        match v {
            2 => add_harmonic_sweep(&mut out, s, n, &[1.0, 0.2, 0.12, 0.06, 0.04], 0.5, |_| f, env),
            3 => {
                // DTMF: one row and one column tone per key.
                const ROWS: [f32; 4] = [697.0, 770.0, 852.0, 941.0];
                const COLUMNS: [f32; 3] = [1209.0, 1336.0, 1477.0];
                let key = [4, 7, 1, 9, 0, 5][k % 6];
                let (row, col) = (ROWS[key / 3 % 4], COLUMNS[key % 3]);
                add_tone(&mut out, s, n, row, &[(1.0, 1.0)], 0.35, env);
                add_tone(&mut out, s, n, col, &[(1.0, 1.0)], 0.35, env);
                // The key's click carries a quarter of each press's energy.
                let tones = 2.0 * 0.35f32.powi(2) / 2.0 * n as f32;
                add_click(&mut out, rng, t, 1.0e-3, 1000.0, 10_000.0, click_gain_for(tones, 1.0e-3, 0.25));
            }
            1 => add_square(&mut out, s, n, 0.5, |_| f, env),
            _ => add_square(&mut out, s, n, 0.4, |_| f, env),
        }
        t += period;
        k += 1;
    }
    if v == 1 {
        // The beeper's horn.
        Biquad::peaking(2500.0, 1.0, 6.0).run(&mut out);
    }
    out
}
