//! Voiced sounds by source–filter synthesis: speech-like babble, baby cries, dog barks, and bird
//! song (frequency-swept whistles). A glottal pulse train (−6 dB/octave, up to 9 kHz) plus
//! aspiration noise goes through four formant resonances; speech adds fricatives (/s/ 4–9 kHz,
//! /ʃ/ 2–5 kHz, /f/ 1–8 kHz) and plosive bursts, barks a noisy onset — where real voices put
//! their energy above 2 kHz.

use super::synth::*;
use rand_chacha::ChaCha8Rng;

/// Formant targets (F1–F4 in Hz) of the vowels /a/, /e/, /i/, /o/, /u/ (adult male; F4 after
/// Peterson & Barney's F3 plus the usual ~1 kHz).
const VOWELS: [[f32; 4]; 5] = [
    [730.0, 1090.0, 2440.0, 3400.0],
    [530.0, 1840.0, 2480.0, 3500.0],
    [270.0, 2290.0, 3010.0, 3700.0],
    [570.0, 840.0, 2410.0, 3300.0],
    [300.0, 870.0, 2240.0, 3300.0],
];

/// Quality factors of the formant resonances F1–F4.
const FORMANT_Q: [f32; 4] = [5.0, 8.0, 10.0, 10.0];
/// Gains of the formant resonances F1–F4 of an adult voice or a bark.
const FORMANT_GAIN: [f32; 4] = [1.0, 0.7, 0.5, 0.35];
/// Gains of F1–F4 of a crying infant: a tense, pressed voice, its upper formants nearly as
/// strong as the first.
const CRY_FORMANT_GAIN: [f32; 4] = [1.0, 1.0, 0.8, 0.5];

/// Adds a voiced segment: a glottal pulse train with fundamental `f0(t)` through four formant
/// band-passes at `formants(t)` (Hz, retuned every 64 samples) with gains `formant_gains`,
/// amplitude `env(t)`, plus `breath` of aspiration noise.
#[allow(clippy::too_many_arguments)]
fn add_voice(
    out: &mut [f32],
    rng: &mut ChaCha8Rng,
    start: usize,
    len: usize,
    gain: f32,
    breath: f32,
    formant_gains: [f32; 4],
    f0: impl Fn(f32) -> f32,
    formants: impl Fn(f32) -> [f32; 4],
    env: impl Fn(f32) -> f32,
) {
    let end = (start + len).min(out.len());
    let q = FORMANT_Q;
    let mut filters: Vec<Biquad> = formants(0.0).iter().zip(q).map(|(&f, q)| Biquad::bandpass(f, q)).collect();
    let mut smooth = Biquad::lowpass(9000.0, 0.707);
    let mut phase = 0.0f32;
    for (i, o) in out[start.min(end)..end].iter_mut().enumerate() {
        let t = i as f32 / SR;
        if i % 64 == 0 {
            for ((filter, &f), q) in filters.iter_mut().zip(formants(t).iter()).zip(q) {
                filter.retune(Biquad::bandpass(f, q));
            }
        }
        phase += f0(t) / SR;
        phase -= phase.floor();
        let source = smooth.process(1.0 - 2.0 * phase) + breath * white(rng);
        let v: f32 = filters.iter_mut().zip(formant_gains).map(|(filter, g)| g * filter.process(source)).sum();
        *o += gain * v * env(t);
    }
}

/// Adds the consonant opening a syllable at `at_s`, drawn at random: none, a fricative (/s/, /ʃ/
/// or /f/: 60–90 ms of band noise) or a plosive (a 10-ms broadband burst).
fn consonant(out: &mut [f32], rng: &mut ChaCha8Rng, at_s: f32) {
    let start = samples(at_s);
    let kind = uniform(rng, 0.0, 1.0);
    let (lo, hi, len_s, gain) = if kind < 0.3 {
        return;
    } else if kind < 0.5 {
        (4000.0, 9000.0, uniform(rng, 0.06, 0.09), 0.6)
    } else if kind < 0.6 {
        (2000.0, 5000.0, uniform(rng, 0.06, 0.09), 0.6)
    } else if kind < 0.7 {
        (1000.0, 8000.0, uniform(rng, 0.05, 0.08), 0.25)
    } else {
        (500.0, 8000.0, 0.012, 0.8)
    };
    add_band_noise(out, rng, start, samples(len_s), lo, hi, gain, move |u| gate(u, len_s, 0.008));
}

/// Speech-like formant babble: syllables of 0.15–0.3 s gliding between vowel targets, with
/// intonation, pauses, fricatives and plosives. Variants differ in voice pitch and tempo.
pub fn speech(variant: usize, rng: &mut ChaCha8Rng) -> Vec<f32> {
    let len = uniform(rng, 3.0, 6.0);
    let mut out = vec![0.0; samples(len)];
    let pitch = [110.0, 130.0, 200.0, 220.0, 160.0][variant % 5] * uniform(rng, 0.9, 1.1);
    let scale = if pitch > 180.0 { 1.15 } else { 1.0 };
    let mut t = 0.05;
    while t < len - 0.4 {
        let words = 2 + (uniform(rng, 0.0, 4.0) as usize);
        for _ in 0..words {
            let syl = uniform(rng, 0.15, 0.3);
            if t + syl > len - 0.05 {
                break;
            }
            let (a, b) =
                (VOWELS[(uniform(rng, 0.0, 5.0) as usize).min(4)], VOWELS[(uniform(rng, 0.0, 5.0) as usize).min(4)]);
            consonant(&mut out, rng, t);
            let start_f0 = pitch * uniform(rng, 0.9, 1.2);
            let slope = uniform(rng, -0.4, 0.2);
            add_voice(
                &mut out,
                rng,
                samples(t + 0.03),
                samples(syl),
                1.0,
                0.05,
                FORMANT_GAIN,
                move |u| start_f0 * (1.0 + slope * u),
                move |u| {
                    let x = (u / syl).clamp(0.0, 1.0);
                    [0, 1, 2, 3].map(|k| scale * (a[k] + (b[k] - a[k]) * x))
                },
                move |u| gate(u, syl, 0.03),
            );
            t += syl + 0.04;
        }
        t += uniform(rng, 0.15, 0.5);
    }
    out
}

/// Baby crying: "waah" cries of 0.5–1.2 s at 350–550 Hz with vibrato, high formants (a small
/// vocal tract) and a harsh, breathy voice, separated by gasps.
pub fn baby_cry(variant: usize, rng: &mut ChaCha8Rng) -> Vec<f32> {
    let len = uniform(rng, 3.0, 5.0);
    let mut out = vec![0.0; samples(len)];
    let pitch = [420.0, 480.0, 380.0, 520.0][variant % 4] * uniform(rng, 0.95, 1.05);
    let mut t = 0.05;
    while t < len - 0.6 {
        let cry = uniform(rng, 0.5, 1.2).min(len - t - 0.05);
        let vib = uniform(rng, 5.0, 8.0);
        add_voice(
            &mut out,
            rng,
            samples(t),
            samples(cry),
            1.0,
            0.3,
            CRY_FORMANT_GAIN,
            move |u| {
                pitch
                    * (1.0 + 0.25 * (u / cry) * (1.0 - u / cry) * 4.0)
                    * (1.0 + 0.03 * (std::f32::consts::TAU * vib * u).sin())
            },
            |_| [1100.0, 2600.0, 4000.0, 5500.0],
            move |u| gate(u, cry, 0.08),
        );
        t += cry + uniform(rng, 0.2, 0.5);
        add_band_noise(&mut out, rng, samples(t - 0.15), samples(0.1), 800.0, 6000.0, 0.15, |u| gate(u, 0.1, 0.03));
    }
    out
}

/// Dog barks: 3–6 short barks (0.15–0.3 s) with a falling pitch, a noisy onset and a breathy,
/// rough voice; small to large dogs.
pub fn dog(variant: usize, rng: &mut ChaCha8Rng) -> Vec<f32> {
    let mut out = vec![0.0; samples(6.0)];
    let (pitch, f1) = [(700.0, 1200.0), (450.0, 900.0), (300.0, 650.0), (550.0, 1000.0), (250.0, 500.0)][variant % 5];
    let barks = 3 + variant % 4;
    let mut t = 0.05;
    for _ in 0..barks {
        let bark = uniform(rng, 0.15, 0.3);
        let p = pitch * uniform(rng, 0.9, 1.1);
        add_voice(
            &mut out,
            rng,
            samples(t),
            samples(bark),
            1.0,
            0.4,
            FORMANT_GAIN,
            move |u| p * (1.0 - 0.4 * u / bark),
            move |_| [f1, 2.2 * f1, 3.5 * f1, 5.0 * f1],
            move |u| attack_decay(u, 0.01, bark / 3.0),
        );
        // The abrupt, noisy onset of a bark.
        add_band_noise(&mut out, rng, samples(t), samples(0.05), 500.0, 7000.0, 0.6, |u| attack_decay(u, 0.002, 0.015));
        t += bark + uniform(rng, 0.12, 0.35);
    }
    truncate_to(out, t.max(1.0))
}

/// Bird song: sequences of whistled chirps sweeping within 2–7 kHz, trills and warbles.
pub fn bird(variant: usize, rng: &mut ChaCha8Rng) -> Vec<f32> {
    let len = uniform(rng, 2.0, 5.0);
    let mut out = vec![0.0; samples(len + 3.0)];
    let base = uniform(rng, 2500.0, 5000.0);
    let mut t = 0.05;
    while t < len {
        let phrase = 3 + (uniform(rng, 0.0, 6.0) as usize);
        for _ in 0..phrase {
            let chirp = uniform(rng, 0.05, 0.15);
            let (f0, f1) = match variant % 5 {
                0 => (base, base * 1.5),
                1 => (base * 1.4, base * 0.8),
                2 => (base, base),
                3 => (base * 0.8, base * 1.2),
                _ => (base * uniform(rng, 0.8, 1.2), base * uniform(rng, 0.8, 1.4)),
            };
            let trill = if variant % 5 == 2 { uniform(rng, 25.0, 40.0) } else { 0.0 };
            add_sweep(
                &mut out,
                samples(t),
                samples(chirp),
                &[(1.0, 1.0), (2.0, 0.1)],
                0.5,
                move |u| (f0 + (f1 - f0) * u / chirp) * (1.0 + 0.1 * (std::f32::consts::TAU * trill * u).sin()),
                move |u| (std::f32::consts::PI * u / chirp).sin().powi(2),
            );
            t += chirp + uniform(rng, 0.02, 0.08);
        }
        t += uniform(rng, 0.2, 0.45);
    }
    truncate_to(out, t)
}
