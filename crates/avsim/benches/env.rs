//! Where an env step's time goes, and BatchEnv throughput in pure Rust (no Python).
//!
//! `cargo bench -p avsim --bench env` prints two tables: per-component costs (render miss, field
//! trace, binaural synthesis, RIR FFT, convolution, spectrogram) on one `replica` scene, and
//! steps/s of a 16-env batch (depth + 16 kHz spectrogram) for the two agent regimes of
//! `docs/BENCHMARKS.md`, "Environment throughput" (~50-step mostly-oracle episodes, 500-step
//! random episodes) over 2 scenes × 8 sources, first
//! visits included (the first reset precomputes the scenes: its time is the "reset" column).
//! Plain `std::time` timing (a few seconds in all), not criterion: the point is the breakdown.

use avsim::acoustics::{AcousticConfig, AcousticField};
use avsim::audio::{SoundBank, Spectrogram, StepConvolver};
use avsim::batch::{BatchEnv, OwnedBuffers};
use avsim::nav::{NavConfig, NavGraph};
use avsim::render::{render, CameraSpec, Sensors};
use avsim::scene::{Preset, Scene};
use avsim::task::EnvConfig;
use avsim::Vec3;
use rand::{RngExt, SeedableRng};
use std::time::Instant;

fn time<T>(reps: usize, mut f: impl FnMut(usize) -> T) -> f64 {
    let t = Instant::now();
    for i in 0..reps {
        std::hint::black_box(f(i));
    }
    t.elapsed().as_secs_f64() / reps as f64
}

fn row(name: &str, seconds: f64) {
    println!("| {name:<44} | {:>10.1} µs |", seconds * 1e6);
}

fn components() -> avsim::Result<()> {
    let scene = Scene::procedural(1_000_003, Preset::Replica)?;
    let nav = NavGraph::build(&scene, &NavConfig::for_preset(Preset::Replica))?;
    let ears: Vec<Vec3> = nav.positions().iter().map(|&p| p + Vec3::Y * 1.25).collect();
    let n = ears.len();
    let camera = CameraSpec::new(128, 128, 90.0)?;
    println!("\nscene replica-1000003: {} triangles, {n} nodes\n", scene.num_triangles());
    println!("| component (one call, 1 thread)                | time          |");
    println!("|----------------------------------------------|---------------|");
    row(
        "render 128×128 depth (miss)",
        time(64, |i| render(&scene, ears[i % n], 90.0 * (i % 4) as f32, &camera, Sensors::DEPTH)),
    );
    row(
        "render 128×128 depth + rgb (miss)",
        time(64, |i| render(&scene, ears[i % n], 90.0 * (i % 4) as f32, &camera, Sensors { depth: true, rgb: true })),
    );
    let config = AcousticConfig::fast();
    row(
        "acoustic field trace, all nodes (fast)",
        time(3, |i| AcousticField::trace(&scene, ears[i * 7 % n], &ears, &config)),
    );
    let field = AcousticField::trace(&scene, ears[0], &ears, &config)?;
    let mean_len: f32 = (0..n).map(|i| field.rir_length_s(i)).sum::<f32>() / n as f32;
    println!("| mean RIR length over receivers                | {:>10.3} s  |", mean_len);
    let sound = SoundBank::new().samples("telephone", 16_000)?;
    for sr in [16_000u32, 44_100] {
        row(
            &format!("binaural synthesis @ {sr} Hz"),
            time(64, |i| field.binaural_rir(i % n, 90.0 * (i % 4) as f32, sr)),
        );
        let rir = field.binaural_rir(1, 0.0, sr)?;
        let mut conv = StepConvolver::new(sr, (config.max_duration_s * sr as f32).ceil() as usize)?;
        row(
            &format!("RIR FFT (2 ch, N={}) @ {sr} Hz", conv.fft_len()),
            time(64, |_| conv.rir_spectrum(&rir.left, &rir.right)),
        );
        let spectrum = conv.rir_spectrum(&rir.left, &rir.right)?;
        let samples = if sr == 16_000 { sound.clone() } else { SoundBank::new().samples("telephone", sr)? };
        row(&format!("source segment FFT @ {sr} Hz"), time(32, |i| conv.source_spectrum(&samples, 3 + i as u64)));
        let source = conv.source_spectrum(&samples, 3)?;
        let (mut l, mut r) = (vec![0.0; sr as usize], vec![0.0; sr as usize]);
        row(
            &format!("convolve (cached spectra) @ {sr} Hz"),
            time(64, |_| conv.render(&source, &spectrum, &mut l, &mut r)),
        );
        let mut spec = Spectrogram::new(sr, sr as usize)?;
        let mut out = vec![0.0; spec.len()];
        row(&format!("spectrogram (2 ch) @ {sr} Hz"), time(64, |_| spec.compute(&l, &r, &mut out)));
    }
    Ok(())
}

fn throughput(label: &str, num_envs: usize, oracle: bool, extra: &str, steps: usize) -> avsim::Result<()> {
    let json = format!(r#"{{"oracle_actions": {oracle}, "num_scenes": 2, "sources_per_scene": 8{extra}}}"#);
    let config = EnvConfig::from_json(&json)?;
    let t0 = Instant::now();
    let mut batch = BatchEnv::new(num_envs, config)?;
    let mut buffers = OwnedBuffers::new(batch.buffer_specs(), batch.num_envs());
    batch.reset(None, None, buffers.buffers()?)?;
    let reset_s = t0.elapsed().as_secs_f64();
    let mut rng = rand_chacha::ChaCha8Rng::seed_from_u64(7);
    let mut actions = vec![0i64; num_envs];
    let t = Instant::now();
    for _ in 0..steps {
        if oracle {
            // Mostly oracle: 10 % random actions, so episodes last ~50 steps.
            let best = buffers.i64s.get("oracle_action").cloned().unwrap_or_default();
            for (a, b) in actions.iter_mut().zip(best) {
                *a = if rng.random::<f32>() < 0.1 { rng.random_range(1..4) } else { b };
            }
        } else {
            for a in actions.iter_mut() {
                *a = rng.random_range(1..4);
            }
        }
        batch.step(&actions, buffers.buffers()?)?;
    }
    let dt = t.elapsed().as_secs_f64();
    let w = batch.world();
    println!(
        "| {label:<40} | {num_envs:>4} | {:>7.2} s | {:>9.0} | {}",
        reset_s,
        (steps * num_envs) as f64 / dt,
        w.cache_report()
    );
    Ok(())
}

fn main() -> avsim::Result<()> {
    let only_batch = std::env::args().any(|a| a == "--batch");
    if !only_batch {
        components()?;
    }
    println!("\n| batch (depth + spectrogram 16 kHz)        | envs | reset    | steps/s   | caches");
    println!("|------------------------------------------|------|----------|-----------|-------");
    throughput("~50-step episodes (90 % oracle)", 16, true, "", 300)?;
    throughput("~50-step episodes, 44.1 kHz", 16, true, r#", "sample_rate": 44100"#, 150)?;
    throughput("500-step random episodes", 16, false, "", 300)?;
    throughput("depth only, random", 16, false, r#", "sensors": ["depth"]"#, 300)?;
    throughput("spectrogram only, random", 16, false, r#", "sensors": ["spectrogram"]"#, 300)?;
    Ok(())
}
