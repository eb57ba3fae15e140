//! Per-step audio cost: overlap-save convolution with cached spectra + spectrogram, at 16 kHz and
//! 44.1 kHz, for 0.5 s and 1 s RIRs (exponentially decaying noise). Single thread.
//!
//! `cargo bench -p avsim --bench audio`

use avsim::audio::convolve::StepConvolver;
use avsim::audio::{SoundBank, Spectrogram};
use criterion::{criterion_group, criterion_main, BenchmarkId, Criterion};
use rand::{RngExt, SeedableRng};
use rand_chacha::ChaCha8Rng;
use std::hint::black_box;
use std::time::Duration;

fn decaying_noise(len: usize, sample_rate_hz: u32, seed: u64) -> Vec<f32> {
    let mut rng = ChaCha8Rng::seed_from_u64(seed);
    let tau = 0.1 * sample_rate_hz as f32;
    (0..len).map(|i| (rng.random::<f32>() * 2.0 - 1.0) * (-(i as f32) / tau).exp()).collect()
}

fn per_step(c: &mut Criterion) {
    let mut group = c.benchmark_group("audio_step");
    group.measurement_time(Duration::from_secs(3)).warm_up_time(Duration::from_secs(1)).sample_size(30);
    for rate in [16_000u32, 44_100] {
        let sound = SoundBank::builtin().samples("telephone", rate).expect("built-in sound");
        for rir_s in [0.5f32, 1.0] {
            let len = (rir_s * rate as f32) as usize;
            let (left, right) = (decaying_noise(len, rate, 1), decaying_noise(len, rate, 2));
            let mut conv = StepConvolver::new(rate, len).expect("convolver");
            let rir = conv.rir_spectrum(&left, &right).expect("rir spectrum");
            let src = conv.source_spectrum(&sound, 7).expect("source spectrum");
            let mut spec = Spectrogram::new(rate, rate as usize).expect("spectrogram");
            let (mut l, mut r) = (vec![0.0; rate as usize], vec![0.0; rate as usize]);
            let mut out = vec![0.0; spec.len()];
            let id = format!("{rate}Hz_rir{rir_s}s");
            group.bench_function(BenchmarkId::new("convolve+spectrogram", &id), |b| {
                b.iter(|| {
                    conv.render(&src, &rir, &mut l, &mut r).expect("render");
                    spec.compute(&l, &r, &mut out).expect("spectrogram");
                    black_box(&out);
                })
            });
            group.bench_function(BenchmarkId::new("convolve", &id), |b| {
                b.iter(|| conv.render(&src, &rir, &mut l, &mut r).expect("render"))
            });
        }
        let mut spec = Spectrogram::new(rate, rate as usize).expect("spectrogram");
        let x = decaying_noise(rate as usize, rate, 3);
        let mut out = vec![0.0; spec.len()];
        group.bench_function(BenchmarkId::new("spectrogram", rate), |b| {
            b.iter(|| spec.compute(&x, &x, &mut out).expect("spectrogram"))
        });
    }
    group.finish();
}

criterion_group!(benches, per_step);
criterion_main!(benches);
