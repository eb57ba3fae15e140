//! Musical sounds: a band (chords, melody, bass and drums), piano (inharmonic partials to
//! ~10 kHz with two detuned strings per note and a hammer knock), plucked strings
//! (Karplus–Strong with a pick click) and chimes (struck tubes). Recorded music owes much of
//! its energy above 2 kHz to cymbals, snare, attacks and bright partials, which all of these keep.

use super::modal::{add_modes, add_resonance, add_strike, click_gain, strike_energy, tuned_modes, Mode, BAR_RATIOS};
use super::synth::*;
use rand_chacha::ChaCha8Rng;

/// Frequency of a note `semitones` above `root_hz`.
fn note(root_hz: f32, semitones: i32) -> f32 {
    root_hz * 2f32.powf(semitones as f32 / 12.0)
}

/// Major-scale degrees (semitones) for melodies.
const MAJOR: [i32; 8] = [0, 2, 4, 5, 7, 9, 11, 12];
/// Pentatonic degrees for chimes.
const PENTATONIC: [i32; 6] = [0, 2, 4, 7, 9, 12];

/// Adds one piano note: partials `k·f·√(1 + B k²)` up to 10 kHz (at most 40), brighter the
/// harder the key is struck (`gain`), decays shortening with k, two strings detuned by ~1 cent
/// (the beating of real unisons), a damper after `dur_s`, and the hammer's knock on the string.
fn piano_note(out: &mut [f32], rng: &mut ChaCha8Rng, at_s: f32, freq_hz: f32, dur_s: f32, gain: f32) {
    let inharmonicity = 0.0004;
    let decay = (1.5 * (261.6 / freq_hz).powf(0.5)).clamp(0.3, 3.0);
    let tilt = 1.3 - 0.5 * gain.clamp(0.0, 1.0);
    let mut modes: Vec<Mode> = Vec::new();
    for k in 1..=40 {
        let k = k as f32;
        let f = freq_hz * k * (1.0 + inharmonicity * k * k).sqrt();
        if f > 10_000.0 {
            break;
        }
        for detune in [0.9997f32, 1.0003] {
            modes.push(Mode { freq_hz: f * detune, amp: 0.5 / k.powf(tilt), decay_s: decay / (1.0 + 0.3 * k) });
        }
    }
    add_modes(out, samples(at_s), samples(dur_s + 1.0), &modes, gain, move |t| {
        if t > dur_s {
            (-(t - dur_s) / 0.1).exp()
        } else {
            1.0
        }
    });
    // The hammer's knock: a few per cent of the note's energy.
    let knock = click_gain_for(gain * gain * strike_energy(&modes, 0.0), 2.0e-3, 0.03);
    add_click(out, rng, at_s, 2.0e-3, 200.0, 6000.0, knock);
}

/// Adds a kick drum at `at_s`: a 150 → 50 Hz pitch drop plus the beater's click (a tenth of its
/// energy).
fn kick(out: &mut [f32], rng: &mut ChaCha8Rng, at_s: f32) {
    let gain = 0.6;
    add_sweep(
        out,
        samples(at_s),
        samples(0.3),
        &[(1.0, 1.0)],
        gain,
        |t| 50.0 + 100.0 * (-t / 0.03).exp(),
        |t| attack_decay(t, 0.001, 0.08),
    );
    let thump = gain * gain / 2.0 * 0.08 / 2.0 * SR;
    add_click(out, rng, at_s, 1.0e-3, 1000.0, 8000.0, click_gain_for(thump, 1.0e-3, 0.1));
}

/// Adds a snare hit at `at_s`: the shell's ~200 Hz mode plus the snares' noise (1–9 kHz).
fn snare(out: &mut [f32], rng: &mut ChaCha8Rng, at_s: f32) {
    let s = samples(at_s);
    add_tone(out, s, samples(0.2), 190.0, &[(1.0, 1.0), (1.6, 0.5)], 0.3, |t| attack_decay(t, 0.001, 0.05));
    add_band_noise(out, rng, s, samples(0.25), 1000.0, 9000.0, 1.2, |t| attack_decay(t, 0.001, 0.06));
}

/// Adds a closed hi-hat at `at_s`: bright metallic noise (3.5–15 kHz) decaying over 25 ms.
fn hihat(out: &mut [f32], rng: &mut ChaCha8Rng, at_s: f32, gain: f32) {
    add_band_noise(out, rng, samples(at_s), samples(0.12), 3500.0, 15_000.0, gain, |t| attack_decay(t, 0.0005, 0.025));
}

/// Music: a four-chord progression (sawtooth pads to 18 kHz) under a stepwise melody, a bass line
/// and a drum kit (kick, snare, hi-hat on eighths), 80–140 bpm. Variant 2 is a drumless ballad
/// (pads, melody and a brushed hi-hat only).
pub fn music(variant: usize, rng: &mut ChaCha8Rng) -> Vec<f32> {
    let bpm = uniform(rng, 80.0, 140.0);
    let beat = 60.0 / bpm;
    let bars = 2;
    let len = (bars * 4 * 4) as f32 * beat / 2.0;
    let len = len.clamp(2.0, 9.0);
    let mut out = vec![0.0; samples(len)];
    let root = note(130.8, (uniform(rng, 0.0, 12.0)) as i32);
    let progressions: [[i32; 4]; 5] = [[0, 7, 9, 5], [0, 5, 7, 0], [9, 5, 0, 7], [0, 9, 5, 7], [2, 7, 0, 0]];
    let prog = progressions[variant % 5];
    let chord_len = len / 4.0;
    let pad = harmonic_amps(200, 1.0);
    for (i, &degree) in prog.iter().enumerate() {
        let minor = degree == 9 || degree == 2;
        let start = samples(i as f32 * chord_len);
        for semis in [0, if minor { 3 } else { 4 }, 7] {
            let f = note(root, degree + semis);
            add_harmonic_sweep(
                &mut out,
                start,
                samples(chord_len),
                &pad,
                0.05,
                move |_| f,
                move |t| gate(t, chord_len, 0.05),
            );
        }
        // Bass: the chord's root an octave down, on every beat.
        let f = note(root / 2.0, degree);
        let mut t = 0.0;
        while t + beat <= chord_len + 1e-3 {
            add_harmonic_sweep(
                &mut out,
                start + samples(t),
                samples(beat),
                &harmonic_amps(60, 1.5),
                0.25,
                move |_| f,
                move |u| gate(u, beat, 0.01) * attack_decay(u, 0.005, 0.3),
            );
            t += beat;
        }
    }
    let mut t = 0.0;
    let mut degree = 4usize;
    while t + beat / 2.0 <= len {
        let step = uniform(rng, -2.0, 3.0) as i32;
        degree = (degree as i32 + step).clamp(0, 7) as usize;
        let f = note(root * 2.0, MAJOR[degree]);
        let d = beat / 2.0;
        add_harmonic_sweep(
            &mut out,
            samples(t),
            samples(d),
            &harmonic_amps(40, 1.0),
            0.25,
            move |_| f,
            move |u| gate(u, d, 0.01) * attack_decay(u, 0.005, 0.4),
        );
        t += d;
    }
    let drums = variant % 5 != 2;
    let eighths = (len / (beat / 2.0)).round() as usize;
    for k in 0..eighths {
        let at = k as f32 * beat / 2.0;
        hihat(&mut out, rng, at, if drums { 1.2 } else { 0.5 });
        if drums && k % 4 == 0 {
            kick(&mut out, rng, at);
        }
        if drums && k % 4 == 2 {
            snare(&mut out, rng, at);
        }
    }
    out
}

/// Piano: arpeggios, scales or chords played on an additive piano (see [`piano_note`]).
pub fn piano(variant: usize, rng: &mut ChaCha8Rng) -> Vec<f32> {
    let len = uniform(rng, 3.0, 6.0);
    let mut out = vec![0.0; samples(len)];
    let root = note(196.0, uniform(rng, 0.0, 12.0) as i32);
    let step = uniform(rng, 0.2, 0.4);
    let pattern: Vec<i32> = match variant % 5 {
        0 => vec![0, 4, 7, 12, 7, 4],
        1 => MAJOR.to_vec(),
        2 => vec![0, 7, 12, 16, 12, 7],
        3 => vec![12, 11, 9, 7, 5, 4, 2, 0],
        _ => vec![0, 3, 7, 10, 12, 10, 7, 3],
    };
    let mut t = 0.02;
    let mut k = 0;
    while t < len - 0.5 {
        let gain = uniform(rng, 0.6, 1.0);
        piano_note(&mut out, rng, t, note(root, pattern[k % pattern.len()]), step * 1.5, gain);
        t += step;
        k += 1;
    }
    out
}

/// Plucked string (Karplus–Strong): guitar-like arpeggios and strums, each pluck with the pick's
/// click on the string.
pub fn guitar(variant: usize, rng: &mut ChaCha8Rng) -> Vec<f32> {
    let len = uniform(rng, 3.0, 6.0);
    let mut out = vec![0.0; samples(len)];
    let root = note(110.0, uniform(rng, 0.0, 7.0) as i32);
    let chord = [0, 7, 12, 16, 19, 24];
    let step = uniform(rng, 0.15, 0.35);
    let strum = variant % 5 == 4;
    let mut t = 0.02;
    let mut k = 0;
    while t < len - 0.3 {
        let notes: Vec<i32> = if strum { chord.to_vec() } else { vec![chord[(k * (1 + variant % 3)) % chord.len()]] };
        for (j, &semis) in notes.iter().enumerate() {
            let f = note(root, semis + if variant % 5 == 3 { 12 } else { 0 });
            let string = pluck(rng, f, samples(2.0), 0.996);
            let at = t + j as f32 * 0.015;
            // The pick's click: a few per cent of the pluck's energy.
            let click = click_gain_for(0.25 * energy(&string), 0.8e-3, 0.03);
            for (o, s) in out.iter_mut().skip(samples(at)).zip(string) {
                *o += 0.5 * s;
            }
            add_click(&mut out, rng, at, 0.8e-3, 1500.0, 10_000.0, click);
        }
        t += if strum { step * 4.0 } else { step };
        k += 1;
    }
    out
}

/// Chimes: tubes struck by a hard mallet — free–free bar partials (1, 2.76, 5.40, 8.93, 13.3)
/// nearly as loud as the fundamental, each decaying at its own rate and beating as a doublet,
/// with the strike's click — on pentatonic notes.
pub fn bells(variant: usize, rng: &mut ChaCha8Rng) -> Vec<f32> {
    let len = uniform(rng, 3.0, 7.0);
    let mut out = vec![0.0; samples(len)];
    let root = note([523.0, 784.0, 392.0, 1046.0][variant % 4], 0);
    let mut excitation = vec![0.0; out.len()];
    // One tube per pentatonic note: all strikes on a tube drive the same modes.
    let mut strikes: Vec<Vec<(f32, f32)>> = vec![Vec::new(); PENTATONIC.len()];
    let mut t = 0.02;
    while t < len - 0.5 {
        let tube = (uniform(rng, 0.0, 6.0) as usize).min(5);
        strikes[tube].push((t, uniform(rng, 0.5, 1.0)));
        t += uniform(rng, 0.15, 0.7);
    }
    for (tube, hits) in strikes.iter().enumerate() {
        let decay = uniform(rng, 0.8, 1.8);
        let modes =
            tuned_modes(note(root, PENTATONIC[tube]), &BAR_RATIOS, &[1.0, 0.9, 0.8, 0.6, 0.4], decay, 0.6, 0.003);
        let click = click_gain(&modes, 0.15e-3, 0.3e-3, 0.08);
        excitation.iter_mut().for_each(|e| *e = 0.0);
        for &(at, strength) in hits {
            add_strike(&mut excitation, at, strength, 0.15e-3);
            add_click(&mut out, rng, at, 0.3e-3, 2000.0, 14_000.0, click * strength);
        }
        add_resonance(&mut out, &excitation, &modes, 1.0);
    }
    out
}
