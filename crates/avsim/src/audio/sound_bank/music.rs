//! Musical sounds: chord progressions with a melody, piano (additive, inharmonic partials with
//! decay), plucked strings (Karplus–Strong) and chimes.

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

/// Adds one piano note: partials `k·f·sqrt(1 + B k²)` with decay shortening with k, plus a
/// short hammer thump.
fn piano_note(out: &mut [f32], rng: &mut ChaCha8Rng, at_s: f32, freq_hz: f32, dur_s: f32, gain: f32) {
    let inharmonicity = 0.0004;
    let partials: Vec<(f32, f32)> = (1..=12)
        .map(|k| {
            let k = k as f32;
            (k * (1.0 + inharmonicity * k * k).sqrt(), 1.0 / k.powf(1.1))
        })
        .collect();
    let start = samples(at_s);
    let len = samples(dur_s + 1.0);
    let decay = (1.5 * (261.6 / freq_hz).powf(0.5)).clamp(0.3, 3.0);
    for (ratio, amp) in partials {
        let d = decay / (1.0 + 0.3 * ratio);
        add_tone(out, start, len, freq_hz, &[(ratio, amp)], gain, move |t| {
            attack_decay(t, 0.003, d) * if t > dur_s { (-(t - dur_s) / 0.1).exp() } else { 1.0 }
        });
    }
    add_noise_burst(out, rng, start, samples(0.02), Biquad::bandpass(freq_hz * 2.0, 1.0), 0.2 * gain, |t| {
        attack_decay(t, 0.001, 0.005)
    });
}

/// Music: a four-chord progression (sawtooth-like pads) under a stepwise melody, 80–140 bpm.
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
    let pad = harmonics(10, 1.0);
    for (i, &degree) in prog.iter().enumerate() {
        let minor = degree == 9 || degree == 2;
        for semis in [0, if minor { 3 } else { 4 }, 7] {
            add_tone(
                &mut out,
                samples(i as f32 * chord_len),
                samples(chord_len),
                note(root, degree + semis),
                &pad,
                0.08,
                move |t| gate(t, chord_len, 0.05),
            );
        }
    }
    let mut t = 0.0;
    let mut degree = 4usize;
    while t + beat / 2.0 <= len {
        let step = uniform(rng, -2.0, 3.0) as i32;
        degree = (degree as i32 + step).clamp(0, 7) as usize;
        let f = note(root * 2.0, MAJOR[degree]);
        let d = beat / 2.0;
        add_tone(&mut out, samples(t), samples(d), f, &harmonics(4, 2.0), 0.3, move |u| {
            gate(u, d, 0.01) * attack_decay(u, 0.005, 0.4)
        });
        t += d;
    }
    out
}

/// Piano: arpeggios, scales or chords played on an additive piano.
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

/// Plucked string (Karplus–Strong): guitar-like arpeggios and strums.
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
            let start = samples(t + j as f32 * 0.015);
            for (o, s) in out.iter_mut().skip(start).zip(string) {
                *o += 0.5 * s;
            }
        }
        t += if strum { step * 4.0 } else { step };
        k += 1;
    }
    out
}

/// Chimes: struck bells with inharmonic partials (1, 2.76, 5.4, 8.93) on pentatonic notes.
pub fn bells(variant: usize, rng: &mut ChaCha8Rng) -> Vec<f32> {
    let len = uniform(rng, 3.0, 7.0);
    let mut out = vec![0.0; samples(len)];
    let root = note([523.0, 784.0, 392.0, 1046.0][variant % 4], 0);
    let partials = [(1.0, 1.0), (2.76, 0.4), (5.4, 0.2), (8.93, 0.1)];
    let mut t = 0.02;
    while t < len - 0.5 {
        let f = note(root, PENTATONIC[(uniform(rng, 0.0, 6.0) as usize).min(5)]);
        let decay = uniform(rng, 0.6, 1.5);
        add_tone(&mut out, samples(t), samples(3.0), f, &partials, uniform(rng, 0.2, 0.4), move |u| {
            attack_decay(u, 0.001, decay)
        });
        t += uniform(rng, 0.15, 0.7);
    }
    out
}
