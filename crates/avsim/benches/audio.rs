//! Per-step audio cost: overlap-save convolution with cached spectra + spectrogram, at 16 kHz and
//! 44.1 kHz, for 0.5 s and 1 s RIRs (exponentially decaying noise); and the inverse real FFT of
//! every convolver size at both rates (after copying in its spectrum, as a step does), at
//! [`next_fast_len`] next to the smallest 7-smooth size of at least as many samples (`fft_size`).
//! Single thread.
//!
//! `cargo bench -p avsim --bench audio`, `cargo bench -p avsim --bench audio -- fft_size`

use avsim::audio::convolve::{is_7_smooth, next_fast_len, planned_rir_len, StepConvolver, RIR_LEN_STEPS};
use avsim::audio::{SoundBank, Spectrogram};
use criterion::{criterion_group, criterion_main, BenchmarkId, Criterion};
use rand::{RngExt, SeedableRng};
use rand_chacha::ChaCha8Rng;
use realfft::num_complex::Complex;
use realfft::RealFftPlanner;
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

/// The inverse real FFT a step runs twice, at each size a convolver may be planned for.
fn fft_size(c: &mut Criterion) {
    let mut group = c.benchmark_group("fft_size");
    group.measurement_time(Duration::from_secs(1)).warm_up_time(Duration::from_millis(300)).sample_size(20);
    let mut planner = RealFftPlanner::<f32>::new();
    for rate in [16_000usize, 44_100] {
        for k in 1..=RIR_LEN_STEPS {
            let min_len = rate + planned_rir_len(k * rate / RIR_LEN_STEPS, rate) - 1;
            let smallest = (min_len..).find(|&n| n % 2 == 0 && is_7_smooth(n)).expect("7-smooth sizes are unbounded");
            for (rule, n) in [("smallest_7_smooth", smallest), ("next_fast_len", next_fast_len(min_len))] {
                let inverse = planner.plan_fft_inverse(n);
                // The inverse FFT uses its input as scratch: each run starts from the same spectrum.
                let template: Vec<Complex<f32>> = (0..=n / 2)
                    .map(|i| Complex::new(1.0 / (1.0 + i as f32), if i == 0 || i == n / 2 { 0.0 } else { 0.5 }))
                    .collect();
                let mut spectrum = template.clone();
                let (mut time, mut scratch) = (inverse.make_output_vec(), inverse.make_scratch_vec());
                let id = format!("{rate}Hz_{k}of{RIR_LEN_STEPS}_min{min_len}_n{n}");
                group.bench_function(BenchmarkId::new(rule, id), |b| {
                    b.iter(|| {
                        spectrum.copy_from_slice(&template);
                        inverse.process_with_scratch(&mut spectrum, &mut time, &mut scratch).expect("inverse FFT");
                        black_box(&time);
                    })
                });
            }
        }
    }
    group.finish();
}

criterion_group!(benches, per_step, fft_size);
criterion_main!(benches);
