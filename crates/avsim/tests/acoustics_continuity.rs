//! Continuity of the synthesised RIR across the early/late boundary (`early_ms` = 50 ms): per band
//! and ear, the energy ratio of the 10 ms before and after the boundary matches the ratio of the
//! traced field itself (both sides come from one accumulator, so the field has no step there).
//!
//! Before the fix the early arrivals were split over two samples by linear interpolation (a
//! low-pass: −4.8 dB on average at Nyquist) and the late noise lacked the head model's diffuse-field
//! gain, so the 8 kHz band jumped up by ≈ 2 dB at 50 ms (left ear, 8 × 3 × 6 m, α = 0.2).

use avsim::acoustics::bands::band_filter;
use avsim::acoustics::{AcousticConfig, AcousticField};
use avsim::geometry::NUM_BANDS;
use avsim::scene::Scene;
use avsim::Vec3;

const SR: u32 = 16_000;

fn window_energy(x: &[f32], t0_ms: usize, t1_ms: usize) -> f64 {
    let (a, b) = (t0_ms * SR as usize / 1000, (t1_ms * SR as usize / 1000).min(x.len()));
    x[a..b].iter().map(|&v| v as f64 * v as f64).sum()
}

/// Sum over `seeds` and eight receivers around `rcv` (±0.4 m, one trace per seed) of: traced energy
/// of band `b` in [40, 50) and [50, 60) ms, and the same for the band-filtered synthesised RIR of
/// each ear (the sums tame the noise of 10 ms band windows). Returns `[band][traced, left, right]` as dB ratios
/// E[40, 50) / E[50, 60).
fn boundary_ratios_db(scene: &Scene, src: Vec3, rcv: Vec3, base: &AcousticConfig, seeds: u64) -> Vec<[f64; 3]> {
    let mut before = [[0.0f64; 3]; NUM_BANDS];
    let mut after = [[0.0f64; 3]; NUM_BANDS];
    for seed in 0..seeds {
        let cfg = AcousticConfig { seed, ..base.clone() };
        let receivers: Vec<Vec3> = (0..8)
            .map(|i| {
                rcv + 0.4
                    * Vec3::new(((i & 1) * 2) as f32 - 1.0, 0.0, ((i >> 1 & 1) * 2) as f32 - 1.0)
                    * (1.0 + (i >> 2) as f32)
                    / 2.0
            })
            .collect();
        let field = AcousticField::trace(scene, src, &receivers, &cfg).unwrap();
        let s = cfg.azimuth_sectors as usize;
        assert_eq!((cfg.early_ms, cfg.early_bin_ms, cfg.late_bin_ms), (50.0, 1.0, 10.0));
        for r in 0..receivers.len() {
            let (early, late) = (field.early(r), field.late(r));
            let rir = field.binaural_rir(r, 0.0, SR).unwrap();
            for b in 0..NUM_BANDS {
                before[b][0] += (40..50)
                    .flat_map(|j| (0..s).map(move |q| (j * s + q) * NUM_BANDS + b))
                    .map(|i| early[i] as f64)
                    .sum::<f64>();
                after[b][0] += late[b] as f64;
                for (k, ch) in [&rir.left, &rir.right].into_iter().enumerate() {
                    let y = band_filter(ch, SR, b);
                    before[b][k + 1] += window_energy(&y, 40, 50);
                    after[b][k + 1] += window_energy(&y, 50, 60);
                }
            }
        }
    }
    (0..NUM_BANDS).map(|b| std::array::from_fn(|k| 10.0 * (before[b][k] / after[b][k]).log10())).collect()
}

/// In two shoeboxes, fast and accurate: for the bands 1–8 kHz (whose filters ring for well under
/// the 10 ms windows) and both ears, the synthesised boundary ratio is the traced one within 1 dB.
#[test]
fn energy_is_continuous_across_the_early_late_boundary() {
    let rooms = [
        ([8.0, 3.0, 6.0], 0.2, Vec3::new(2.0, 1.5, 2.0), Vec3::new(6.0, 1.25, 4.5)),
        ([5.0, 2.7, 4.0], 0.15, Vec3::new(1.2, 1.4, 1.0), Vec3::new(3.6, 1.3, 2.9)),
    ];
    for (size, alpha, src, rcv) in rooms {
        let scene = Scene::shoebox(size, &[alpha]).unwrap();
        for (name, config, seeds) in [("fast", AcousticConfig::fast(), 8), ("accurate", AcousticConfig::accurate(), 4)]
        {
            let ratios = boundary_ratios_db(&scene, src, rcv, &config, seeds);
            for (b, [traced, left, right]) in ratios.iter().enumerate().skip(3) {
                eprintln!("{size:?} {name} band {b}: traced {traced:.2} dB, left {left:.2}, right {right:.2}");
                for (ear, r) in [("left", left), ("right", right)] {
                    assert!(
                        (r - traced).abs() < 1.0,
                        "{size:?} {name} band {b} {ear}: E[40,50)/E[50,60) = {r:.2} dB, traced field {traced:.2} dB"
                    );
                }
            }
        }
    }
}
