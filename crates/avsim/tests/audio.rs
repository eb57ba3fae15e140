//! Integration tests of `avsim::audio`: spectrogram, per-step convolution, WAV, resampling and the
//! sound bank. Reference values come from formulas or brute-force implementations.

use avsim::audio::convolve::{SegmentKey, StepConvolver};
use avsim::audio::sound_bank::{Split, TELEPHONE};
use avsim::audio::spectrogram::{Spectrogram, HOP_LENGTH, N_FFT};
use avsim::audio::{load_wav, resample, spectrogram, SoundBank};
use avsim::Error;
use rand::{RngExt, SeedableRng};
use rand_chacha::ChaCha8Rng;
use std::collections::{HashMap, HashSet};
use std::f64::consts::TAU;

fn noise(n: usize, seed: u64) -> Vec<f32> {
    let mut rng = ChaCha8Rng::seed_from_u64(seed);
    (0..n).map(|_| rng.random::<f32>() * 2.0 - 1.0).collect()
}

fn sine(freq_hz: f64, sample_rate_hz: u32, n: usize, amp: f64) -> Vec<f32> {
    (0..n).map(|i| (amp * (TAU * freq_hz * i as f64 / sample_rate_hz as f64).sin()) as f32).collect()
}

// ---------------------------------------------------------------- spectrogram

#[test]
fn spectrogram_shapes_at_16k_and_44k() {
    for (rate, t) in [(16_000u32, 26usize), (44_100, 69)] {
        let x = noise(rate as usize, 1);
        let (out, shape) = spectrogram(&x, &x, rate).unwrap();
        assert_eq!(shape, (65, t, 2));
        assert_eq!(out.len(), 65 * t * 2);
        assert!(out.iter().all(|v| v.is_finite() && *v >= 0.0));
    }
}

#[test]
fn spectrogram_of_silence_is_zero_and_channels_are_separate() {
    let n = 16_000;
    let x = noise(n, 2);
    let silent = vec![0.0; n];
    let (out, (_, t, c)) = spectrogram(&x, &silent, 16_000).unwrap();
    assert_eq!(c, 2);
    // Both ears share one complex FFT, so the silent ear holds the loud one's rounding error: a few
    // 1e-7 of its largest value, never more than 1e-5 of it.
    let loudest = out.chunks_exact(2).map(|p| p[0]).fold(0.0f32, f32::max);
    let leak = out.chunks_exact(2).map(|p| p[1]).fold(0.0f32, f32::max);
    assert!(leak <= 1e-5 * loudest, "silent ear {leak:e} vs loud ear {loudest:e}");
    assert!(out.chunks_exact(2).take(t).any(|p| p[0] > 0.1));
    let (silence, _) = spectrogram(&silent, &silent, 16_000).unwrap();
    assert!(silence.iter().all(|&v| v == 0.0), "silence in both ears must give exact zeros");
}

/// Brute-force reference of one pooled value: DFT of every centred, zero-padded, windowed frame.
fn reference_pooled(x: &[f32], row: usize, col: usize) -> f64 {
    let window: Vec<f64> = (0..400).map(|n| 0.5 - 0.5 * (TAU * n as f64 / 400.0).cos()).collect();
    let frames = 1 + x.len() / HOP_LENGTH;
    let mut sum = 0.0;
    for t in col * 4..(col * 4 + 4).min(frames) {
        for bin in row * 4..(row * 4 + 4).min(257) {
            let (mut re, mut im) = (0.0, 0.0);
            for (j, w) in window.iter().enumerate() {
                let idx = (t * HOP_LENGTH + 56 + j) as isize - (N_FFT / 2) as isize;
                let v = if idx >= 0 && (idx as usize) < x.len() { x[idx as usize] as f64 } else { 0.0 };
                let phase = -TAU * bin as f64 * (j + 56) as f64 / N_FFT as f64;
                re += v * w * phase.cos();
                im += v * w * phase.sin();
            }
            sum += (re * re + im * im).sqrt();
        }
    }
    (sum / 16.0).ln_1p()
}

#[test]
fn spectrogram_matches_brute_force_dft_including_edges() {
    let x = noise(3_333, 3);
    let (out, (rows, cols, _)) = spectrogram(&x, &x, 16_000).unwrap();
    assert_eq!(cols, (1 + 3_333 / 160usize).div_ceil(4));
    for &(r, c) in &[(0, 0), (1, 3), (10, 2), (64, cols - 1), (rows - 2, cols - 1), (32, 0)] {
        let expected = reference_pooled(&x, r, c);
        let got = out[(r * cols + c) * 2] as f64;
        assert!((got - expected).abs() < 1e-4, "({r}, {c}): {got} vs {expected}");
    }
}

#[test]
fn stft_of_a_sine_peaks_at_its_bin() {
    // 2 kHz at 16 kHz is exactly bin 64 of a 512-point FFT → pooled row 16.
    let rate = 16_000;
    let x = sine(2_000.0, rate, rate as usize, 0.5);
    let (out, (rows, cols, _)) = spectrogram(&x, &x, rate).unwrap();
    let mid = cols / 2;
    let column: Vec<f32> = (0..rows).map(|r| out[(r * cols + mid) * 2]).collect();
    let peak = column.iter().enumerate().max_by(|a, b| a.1.total_cmp(b.1)).map(|(i, _)| i).unwrap();
    assert_eq!(peak, 64 / 4);
    // Bin 64 alone carries |X| = 0.5 · Σw / 2 = 0.5 · 200 / 2 = 50 in each of the 4 frames of the
    // block, so the pooled value is at least log1p(4 · 50 / 16); far rows hold only leakage.
    let lower = (4.0f32 * 50.0 / 16.0).ln_1p();
    assert!(column[peak] >= lower - 1e-4, "{} < {lower}", column[peak]);
    assert!(column[0] < 0.05 && column[40] < 0.05, "leakage {} {}", column[0], column[40]);
}

#[test]
fn spectrogram_rejects_bad_inputs() {
    assert!(matches!(Spectrogram::new(4_000, 100), Err(Error::InvalidArgument { .. })));
    assert!(Spectrogram::new(16_000, 0).is_err());
    let mut s = Spectrogram::new(16_000, 100).unwrap();
    let mut out = vec![0.0; s.len()];
    assert!(s.compute(&[0.0; 99], &[0.0; 100], &mut out).is_err());
    assert!(s.compute(&[0.0; 100], &[0.0; 100], &mut out[1..]).is_err());
    assert!(spectrogram(&[0.0; 10], &[0.0; 11], 16_000).is_err());
}

// ---------------------------------------------------------------- per-step convolution

/// y[n] for n ∈ [t·sr, (t+1)·sr) of the looped sound convolved with h, by direct summation.
fn brute_force_step(sound: &[f32], h: &[f32], sr: usize, t: usize) -> Vec<f64> {
    (t * sr..(t + 1) * sr)
        .map(|n| {
            h.iter()
                .enumerate()
                .filter(|(k, _)| *k <= n)
                .map(|(k, &hk)| hk as f64 * sound[(n - k) % sound.len()] as f64)
                .sum()
        })
        .collect()
}

#[test]
fn overlap_save_equals_direct_convolution_of_the_looped_source() {
    // Sample rate scaled down (8 kHz is the minimum rate; short sounds and RIRs keep it quick).
    let sr = 8_000u32;
    let sound = noise(5_000, 10); // shorter than a second: it wraps within a step
    for rir_len in [700usize, 12_345] {
        let left = noise(rir_len, 11);
        let right: Vec<f32> =
            noise(rir_len, 12).iter().enumerate().map(|(i, v)| v * (-(i as f32) / 2_000.0).exp()).collect();
        let mut conv = StepConvolver::new(sr, rir_len).unwrap();
        let rir = conv.rir_spectrum(&left, &right).unwrap();
        let (mut out_l, mut out_r) = (vec![0.0; sr as usize], vec![0.0; sr as usize]);
        for t in [0u64, 1, 2, 5] {
            let src = conv.source_spectrum(&sound, t).unwrap();
            conv.render(&src, &rir, &mut out_l, &mut out_r).unwrap();
            for (out, h) in [(&out_l, &left), (&out_r, &right)] {
                let expected = brute_force_step(&sound, h, sr as usize, t as usize);
                let scale = expected.iter().fold(0.0f64, |m, v| m.max(v.abs()));
                let err = out.iter().zip(&expected).map(|(&a, &b)| (a as f64 - b).abs()).fold(0.0, f64::max);
                assert!(err < 1e-5 * scale.max(1.0), "L = {rir_len}, t = {t}: max error {err} (scale {scale})");
            }
        }
    }
}

#[test]
fn cached_source_spectra_are_reused_by_segment_key() {
    let sr = 8_000u32;
    let sound = noise(16_000, 20);
    let mut conv = StepConvolver::new(sr, 1_000).unwrap();
    assert_eq!(conv.segment_key(sound.len(), 0), SegmentKey::Warmup(0));
    assert_eq!(conv.segment_key(sound.len(), 1), conv.segment_key(sound.len(), 3));
    let h = noise(1_000, 21);
    let rir = conv.rir_spectrum(&h, &h).unwrap();
    let (mut a, mut b) = (vec![0.0; 8_000], vec![0.0; 8_000]);
    let (mut c, mut d) = (vec![0.0; 8_000], vec![0.0; 8_000]);
    let s1 = conv.source_spectrum(&sound, 1).unwrap();
    conv.render(&s1, &rir, &mut a, &mut b).unwrap();
    let s3 = conv.source_spectrum(&sound, 3).unwrap();
    conv.render(&s3, &rir, &mut c, &mut d).unwrap();
    assert_eq!(a, c);
    assert_eq!(b, d);
}

#[test]
fn convolver_rejects_bad_inputs() {
    assert!(StepConvolver::new(16_000, 0).is_err());
    assert!(StepConvolver::new(1_000, 10).is_err());
    let mut conv = StepConvolver::new(8_000, 100).unwrap();
    assert!(conv.rir_spectrum(&[0.0; 101], &[0.0; 101]).is_err());
    assert!(conv.rir_spectrum(&[0.0; 10], &[0.0; 11]).is_err());
    assert!(conv.source_spectrum(&[], 0).is_err());
    let other = StepConvolver::new(8_000, 5_000).unwrap().rir_spectrum(&[1.0], &[1.0]).unwrap();
    let src = conv.source_spectrum(&[1.0; 10], 0).unwrap();
    let (mut l, mut r) = (vec![0.0; 8_000], vec![0.0; 8_000]);
    assert!(conv.render(&src, &other, &mut l, &mut r).is_err());
    let rir = conv.rir_spectrum(&[1.0], &[1.0]).unwrap();
    assert!(conv.render(&src, &rir, &mut l[1..], &mut r).is_err());
}

// ---------------------------------------------------------------- WAV

fn write_wav(path: &std::path::Path, spec: hound::WavSpec, frames: &[Vec<f64>]) {
    let mut w = hound::WavWriter::create(path, spec).unwrap();
    for frame in frames {
        for &v in frame {
            match spec.sample_format {
                hound::SampleFormat::Float => w.write_sample(v as f32).unwrap(),
                hound::SampleFormat::Int => {
                    let max = (1i64 << (spec.bits_per_sample - 1)) as f64;
                    let q = (v * max).round().clamp(-max, max - 1.0) as i32;
                    if spec.bits_per_sample == 8 {
                        w.write_sample(q as i8).unwrap()
                    } else if spec.bits_per_sample == 16 {
                        w.write_sample(q as i16).unwrap()
                    } else {
                        w.write_sample(q).unwrap()
                    }
                }
            }
        }
    }
    w.finalize().unwrap();
}

#[test]
fn wav_round_trip_all_formats_and_stereo_mixdown() {
    let dir = tempfile::tempdir().unwrap();
    let n = 1_000;
    let left: Vec<f64> = (0..n).map(|i| 0.5 * (i as f64 * 0.05).sin()).collect();
    let right: Vec<f64> = (0..n).map(|i| -0.25 * (i as f64 * 0.011).cos()).collect();
    let cases = [
        (hound::SampleFormat::Int, 8u16, 1e-2),
        (hound::SampleFormat::Int, 16, 1e-4),
        (hound::SampleFormat::Int, 24, 1e-6),
        (hound::SampleFormat::Int, 32, 1e-6),
        (hound::SampleFormat::Float, 32, 1e-7),
    ];
    for (format, bits, tol) in cases {
        for channels in [1u16, 2] {
            let spec = hound::WavSpec { channels, sample_rate: 22_050, bits_per_sample: bits, sample_format: format };
            let frames: Vec<Vec<f64>> =
                (0..n).map(|i| if channels == 1 { vec![left[i]] } else { vec![left[i], right[i]] }).collect();
            let path = dir.path().join(format!("{format:?}{bits}_{channels}.wav"));
            write_wav(&path, spec, &frames);
            let (mono, rate) = load_wav(&path).unwrap();
            assert_eq!(rate, 22_050);
            assert_eq!(mono.len(), n);
            for (i, &v) in mono.iter().enumerate() {
                let expected = if channels == 1 { left[i] } else { 0.5 * (left[i] + right[i]) };
                assert!(
                    (v as f64 - expected).abs() < tol,
                    "{format:?} {bits} bit, {channels} ch, sample {i}: {v} vs {expected}"
                );
            }
        }
    }
}

#[test]
fn bad_wavs_are_reported() {
    let dir = tempfile::tempdir().unwrap();
    let missing = dir.path().join("missing.wav");
    assert!(matches!(load_wav(&missing), Err(Error::Io { .. })));

    let empty = dir.path().join("empty.wav");
    std::fs::write(&empty, b"").unwrap();
    assert!(matches!(load_wav(&empty), Err(Error::Format { .. })));

    let text = dir.path().join("text.wav");
    std::fs::write(&text, b"this is not a RIFF file at all, just some text").unwrap();
    match load_wav(&text) {
        Err(e @ Error::Format { .. }) => assert!(e.to_string().contains("text.wav"), "{e}"),
        other => panic!("expected a format error, got {other:?}"),
    }

    let spec = hound::WavSpec {
        channels: 1,
        sample_rate: 16_000,
        bits_per_sample: 16,
        sample_format: hound::SampleFormat::Int,
    };
    let good = dir.path().join("good.wav");
    write_wav(&good, spec, &vec![vec![0.1]; 1_000]);
    let bytes = std::fs::read(&good).unwrap();
    let truncated = dir.path().join("truncated.wav");
    std::fs::write(&truncated, &bytes[..bytes.len() - 501]).unwrap();
    assert!(matches!(load_wav(&truncated), Err(Error::Format { .. })));

    let zero = dir.path().join("zero.wav");
    write_wav(&zero, spec, &[]);
    assert!(matches!(load_wav(&zero), Err(Error::InvalidArgument { .. })));
}

// ---------------------------------------------------------------- resampling

/// Amplitude and phase-free frequency estimate by least-squares fit of a sine at `freq_hz`.
fn tone_amplitude(x: &[f32], freq_hz: f64, sample_rate_hz: u32) -> f64 {
    let (mut s, mut c) = (0.0, 0.0);
    for (i, &v) in x.iter().enumerate() {
        let p = TAU * freq_hz * i as f64 / sample_rate_hz as f64;
        s += v as f64 * p.sin();
        c += v as f64 * p.cos();
    }
    2.0 * (s * s + c * c).sqrt() / x.len() as f64
}

fn rms(x: &[f32]) -> f64 {
    (x.iter().map(|&v| (v as f64).powi(2)).sum::<f64>() / x.len() as f64).sqrt()
}

#[test]
fn resampling_keeps_a_1khz_sine_and_suppresses_aliases() {
    let x = sine(1_000.0, 44_100, 44_100, 0.8);
    let y = resample(&x, 44_100, 16_000);
    assert_eq!(y.len(), 16_000);
    let core = &y[1_000..15_000]; // away from the zero-padded edges
    let amp = tone_amplitude(core, 1_000.0, 16_000);
    assert!((amp - 0.8).abs() < 0.008, "amplitude {amp}");
    // Frequency: the 1 kHz fit explains almost all the energy (a 1 % frequency error would not).
    assert!((rms(core) - 0.8 / 2f64.sqrt()).abs() < 0.008 && tone_amplitude(core, 1_010.0, 16_000) < 0.1);
    // Tones above the new Nyquist frequency (8 kHz) would alias (10 kHz → 6 kHz, 12 kHz → 4 kHz):
    // they must be suppressed by more than 60 dB.
    let alias = resample(&sine(10_000.0, 44_100, 44_100, 0.8), 44_100, 16_000);
    let alias_rms = rms(&alias[1_000..15_000]);
    assert!(alias_rms < 0.8 * 1e-3, "alias rms {alias_rms}");
    let high = resample(&sine(12_000.0, 44_100, 44_100, 0.8), 44_100, 16_000);
    assert!(rms(&high[1_000..15_000]) < 0.8 * 1e-3);
}

#[test]
fn upsampling_interpolates_a_sine() {
    let x = sine(440.0, 16_000, 16_000, 0.5);
    let y = resample(&x, 16_000, 44_100);
    assert_eq!(y.len(), 44_100);
    let expected = sine(440.0, 44_100, 44_100, 0.5);
    let err = y[2_000..42_000].iter().zip(&expected[2_000..42_000]).map(|(a, b)| (a - b).abs()).fold(0.0f32, f32::max);
    assert!(err < 1e-3, "max error {err}");
}

// ---------------------------------------------------------------- sound bank

#[test]
fn sound_bank_size_split_and_categories() {
    let bank = SoundBank::new();
    assert_eq!(bank.len(), 102);
    assert_eq!(bank.split(Split::Train).len(), 73);
    assert_eq!(bank.split(Split::Val).len(), 11);
    assert_eq!(bank.split(Split::Test).len(), 18);
    assert_eq!(bank.info(TELEPHONE).unwrap().split, Split::Train);
    let names: HashSet<&str> = bank.names().into_iter().collect();
    assert_eq!(names.len(), 102);
    let mut categories: HashMap<String, usize> = HashMap::new();
    for name in bank.names() {
        *categories.entry(bank.info(name).unwrap().category).or_default() += 1;
    }
    assert!(categories.len() >= 18, "{} categories", categories.len());
    let held_out: HashSet<String> = bank.split(Split::Test).iter().map(|n| bank.info(n).unwrap().category).collect();
    assert!(held_out.len() >= 10, "test sounds come from only {} categories", held_out.len());
    assert!(bank.info("no_such_sound").is_err());
    assert!(bank.samples(TELEPHONE, 7_999).unwrap_err().to_string().contains("7999"));
}

#[test]
fn every_builtin_sound_is_valid() {
    let bank = SoundBank::builtin();
    for name in bank.names() {
        let sound = bank.get(name).unwrap();
        let seconds = sound.samples.len() as f64 / sound.sample_rate_hz as f64;
        assert!((1.0..=10.0).contains(&seconds), "{name}: {seconds} s");
        assert!(sound.samples.iter().all(|v| v.is_finite() && v.abs() <= 1.0), "{name}: not finite or clipping");
        let r = rms(&sound.samples);
        assert!(r > 0.01, "{name}: rms {r}");
        // Loop point: the jump from the last to the first sample is no larger than typical steps.
        let jump = (sound.samples[0] - sound.samples[sound.samples.len() - 1]).abs();
        let typical = sound.samples.windows(2).map(|w| (w[1] - w[0]).abs()).fold(0.0f32, f32::max);
        assert!(jump <= typical + 1e-6, "{name}: click at the loop point ({jump} > {typical})");
    }
}

/// Longest stretch of the looped sound (50 ms frames, wrapping around) quieter than −40 dB
/// relative to its RMS, seconds.
fn longest_quiet_s(x: &[f32], sample_rate_hz: u32) -> f64 {
    let frame = sample_rate_hz as usize / 20;
    let threshold = 0.01 * rms(x);
    let quiet: Vec<bool> = x.chunks_exact(frame).map(|c| rms(c) < threshold).collect();
    let (mut best, mut run) = (0usize, 0usize);
    for &q in quiet.iter().chain(&quiet) {
        run = if q { run + 1 } else { 0 };
        best = best.max(run);
    }
    best.min(quiet.len()) as f64 * 0.05
}

#[test]
fn every_heard_second_of_every_sound_holds_sound() {
    // The agent hears one second per step: a loop with long silences would leave steps without
    // any cue but the reverberant tail.
    let bank = SoundBank::builtin();
    let gaps: Vec<(String, f64)> = bank
        .names()
        .into_iter()
        .map(|name| (name.to_string(), longest_quiet_s(&bank.samples(name, 16_000).unwrap(), 16_000)))
        .filter(|(_, gap)| *gap >= 0.75)
        .collect();
    assert!(gaps.is_empty(), "sounds with silent stretches ≥ 0.75 s: {gaps:?}");
}

#[test]
fn sound_synthesis_is_deterministic_and_resampled_on_request() {
    let a = SoundBank::new();
    let b = SoundBank::new();
    for name in ["telephone", "speech_2", "guitar_4", "rain_1"] {
        let x = a.samples(name, 16_000).unwrap();
        let y = b.samples(name, 16_000).unwrap();
        assert_eq!(
            x.iter().map(|v| v.to_bits()).collect::<Vec<_>>(),
            y.iter().map(|v| v.to_bits()).collect::<Vec<_>>()
        );
        let native = a.get(name).unwrap();
        assert_eq!(x.len(), (native.samples.len() * 16_000).div_ceil(44_100));
    }
    assert_ne!(&*a.samples("siren_0", 16_000).unwrap(), &*a.samples("siren_1", 16_000).unwrap());
}

#[test]
fn user_wavs_join_the_bank() {
    let dir = tempfile::tempdir().unwrap();
    let path = dir.path().join("mine.wav");
    let spec = hound::WavSpec {
        channels: 2,
        sample_rate: 22_050,
        bits_per_sample: 16,
        sample_format: hound::SampleFormat::Int,
    };
    write_wav(&path, spec, &(0..22_050).map(|i| vec![0.3 * (i as f64 * 0.1).sin(), 0.0]).collect::<Vec<_>>());
    let mut bank = SoundBank::new();
    bank.add_wav("mine", &path, Split::Test).unwrap();
    assert_eq!(bank.len(), 103);
    assert_eq!(bank.split(Split::Test).len(), 19);
    assert_eq!(bank.info("mine").unwrap().category, "user");
    assert_eq!(bank.samples("mine", 16_000).unwrap().len(), 16_000);
    assert!(bank.add_wav("mine", &path, Split::Train).is_err());
    assert!(bank.add_wav("other", dir.path().join("nope.wav"), Split::Train).is_err());
}
