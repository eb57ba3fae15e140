//! Acoustics validation: analytic direct path, Eyring reverberation times, the spherical-head ITD
//! and head shadow, walls versus doors, determinism across thread counts, memory, caches, errors.

use avsim::acoustics::bands::band_filter;
use avsim::acoustics::config::{AIR_ABSORPTION_PER_M, SPEED_OF_SOUND_M_S};
use avsim::acoustics::metrics::{schroeder_rt60, shoebox_eyring_rt60};
use avsim::acoustics::{binaural_rir, AcousticConfig, AcousticField};
use avsim::geometry::{Material, TriangleMesh};
use avsim::scene::{Scene, SceneSource};
use avsim::Vec3;

fn energy(x: &[f32]) -> f64 {
    x.iter().map(|&v| v as f64 * v as f64).sum()
}

fn argmax_abs(x: &[f32]) -> usize {
    x.iter().enumerate().fold((0, 0.0f32), |best, (i, &v)| if v.abs() > best.1 { (i, v.abs()) } else { best }).0
}

/// In a fully absorbing room only the direct sound arrives: its delay is d/c to the sample and its
/// amplitude falls as 1/d.
#[test]
fn direct_path_delay_is_d_over_c_and_level_falls_as_inverse_distance() {
    let scene = Scene::shoebox([20.0, 10.0, 20.0], &[1.0]).unwrap();
    let sr = 16_000u32;
    let step = SPEED_OF_SOUND_M_S / sr as f32; // metres per sample
    let source = Vec3::new(10.0, 5.0, 5.0);
    // Receivers straight behind the source's −z side so the source is in front at yaw 0 (no ITD);
    // integer sample delays so the sampled peaks are not reduced by fractional placement.
    let dists = [100.0 * step, 300.0 * step];
    let receivers: Vec<Vec3> = dists.iter().map(|d| source + Vec3::new(0.0, 0.0, *d)).collect();
    let config = AcousticConfig { air_absorption: false, ..AcousticConfig::fast() };
    let field = AcousticField::trace(&scene, source, &receivers, &config).unwrap();
    let mut peaks = Vec::new();
    for (i, d) in dists.iter().enumerate() {
        let rir = field.binaural_rir(i, 0.0, sr).unwrap();
        for ch in [&rir.left, &rir.right] {
            let expected = d / SPEED_OF_SOUND_M_S * sr as f32;
            let got = argmax_abs(ch) as f32;
            assert!((got - expected).abs() <= 1.0, "receiver {i}: peak at {got}, expected {expected}");
        }
        peaks.push(rir.left[argmax_abs(&rir.left)].abs());
        assert!(field.direct(i).visible);
    }
    let ratio = peaks[0] / peaks[1];
    assert!((ratio / 3.0 - 1.0).abs() < 0.03, "peak ratio {ratio}, expected 3 (= inverse distance ratio)");
}

/// A closed box room `[0, size]` built from 0.2 m slabs (outward faces point into the room), every
/// surface with broadband absorption `alpha` and scattering `scattering`.
fn slab_shoebox(size: [f32; 3], alpha: f32, scattering: f32) -> Scene {
    let mut mesh = TriangleMesh::default();
    let m = mesh.add_material(Material::with_absorption("slab", [alpha; 7], scattering));
    let [x, y, z] = size;
    let t = 0.2;
    let b = |mesh: &mut TriangleMesh, min: [f32; 3], max: [f32; 3]| mesh.push_box(Vec3::from(min), Vec3::from(max), m);
    b(&mut mesh, [-t, -t, -t], [x + t, 0.0, z + t]);
    b(&mut mesh, [-t, y, -t], [x + t, y + t, z + t]);
    b(&mut mesh, [-t, 0.0, -t], [0.0, y, z + t]);
    b(&mut mesh, [x, 0.0, -t], [x + t, y, z + t]);
    b(&mut mesh, [0.0, 0.0, -t], [x, y, 0.0]);
    b(&mut mesh, [0.0, 0.0, z], [x, y, z + t]);
    Scene::from_mesh(mesh, SceneSource::Mesh, vec![]).unwrap()
}

/// Reverberation time of the 1 kHz band of a synthesised RIR (left ear) at 16 kHz.
fn rt60_1khz(scene: &Scene, size: [f32; 3], config: &AcousticConfig, decay_db: f32) -> f32 {
    let source = Vec3::new(size[0] * 0.3, 1.4, size[2] * 0.35);
    let receiver = Vec3::new(size[0] * 0.7, 1.25, size[2] * 0.6);
    let rir = binaural_rir(scene, source, receiver, 30.0, 16_000, config).unwrap();
    schroeder_rt60(&band_filter(&rir.left, 16_000, 3), 16_000, decay_db).unwrap()
}

/// Schroeder reverberation times of the 1 kHz band of synthesised RIRs agree with Eyring's formula
/// (with air absorption) within 15 %.
///
/// Eyring assumes a diffuse field. The stock `Scene::shoebox` has scattering 0.1: in the near-cubic
/// 5 × 3 × 4 m room its T30 stays within 10 % of Eyring, but in the flat 8 × 3 × 6 m room the
/// slowly mixing horizontal paths lengthen the decay by up to 30 % (pyroomacoustics shows the same
/// trend, docs/BENCHMARKS.md "Acoustics"). So both sizes are also tested with diffusely reflecting
/// walls (scattering 0.6), with T20 (−5 … −25 dB) since at α = 0.5 the 30 dB range ends within
/// the first few orders of reflection.
#[test]
fn shoebox_rt60_matches_eyring_within_15_percent() {
    let config = AcousticConfig { num_rays: 10_000, ..AcousticConfig::accurate() };
    let mut report = Vec::new();
    let mut check = |label: String, measured: f32, eyring: f32| {
        report.push(format!("{label}: {measured:.3} s, Eyring {eyring:.3} s"));
        assert!((measured / eyring - 1.0).abs() < 0.15, "{}", report.join("\n"));
    };
    for alpha in [0.1, 0.2, 0.3, 0.5] {
        let size = [5.0, 3.0, 4.0];
        let eyring = shoebox_eyring_rt60(size, alpha, AIR_ABSORPTION_PER_M[3]);
        let scene = Scene::shoebox(size, &[alpha]).unwrap();
        check(format!("Scene::shoebox {size:?} α={alpha} T30"), rt60_1khz(&scene, size, &config, 30.0), eyring);
        for size in [[5.0, 3.0, 4.0], [8.0, 3.0, 6.0]] {
            let eyring = shoebox_eyring_rt60(size, alpha, AIR_ABSORPTION_PER_M[3]);
            let scene = slab_shoebox(size, alpha, 0.6);
            check(format!("diffuse {size:?} α={alpha} T20"), rt60_1khz(&scene, size, &config, 20.0), eyring);
        }
    }
    println!("{}", report.join("\n"));
}

/// A source 90° to the left: the right ear lags by Woodworth's ≈ 0.656 ms and the left ear is
/// louder above 2 kHz.
#[test]
fn source_on_the_left_gives_woodworth_itd_and_left_ear_high_frequency_advantage() {
    let scene = Scene::shoebox([10.0, 4.0, 10.0], &[0.6]).unwrap();
    let listener = Vec3::new(6.0, 1.25, 5.0);
    let source = listener + Vec3::new(-3.0, 0.0, 0.0); // yaw 0 faces −z: −x is the left
    let sr = 48_000u32;
    let rir = binaural_rir(&scene, source, listener, 0.0, sr, &AcousticConfig::fast()).unwrap();
    let onset = (3.0 / SPEED_OF_SOUND_M_S * sr as f32) as usize;
    let (a, b) = (onset - 100, onset + (0.003 * sr as f32) as usize);
    let (l, r) = (&rir.left[a..b], &rir.right[a..b]);
    // Lag of the right channel behind the left by cross-correlation, −2 … +2 ms.
    let max_lag = (0.002 * sr as f32) as isize;
    let mut best = (0isize, f64::MIN);
    for lag in -max_lag..=max_lag {
        let mut c = 0.0f64;
        for (i, &x) in l.iter().enumerate() {
            let j = i as isize + lag;
            if j >= 0 && (j as usize) < r.len() {
                c += x as f64 * r[j as usize] as f64;
            }
        }
        if c > best.1 {
            best = (lag, c);
        }
    }
    let itd_ms = best.0 as f32 / sr as f32 * 1000.0;
    assert!((0.6..=0.7).contains(&itd_ms), "ITD {itd_ms} ms");
    for band in 4..7 {
        let (el, er) = (energy(&band_filter(l, sr, band)), energy(&band_filter(r, sr, band)));
        assert!(el > 2.0 * er, "band {band}: left {el} vs right {er}");
    }
    // Turning around (yaw 180) swaps the ears.
    let turned = binaural_rir(&scene, source, listener, 180.0, sr, &AcousticConfig::fast()).unwrap();
    let (l2, r2) = (&turned.left[a..b], &turned.right[a..b]);
    assert!(energy(&band_filter(r2, sr, 5)) > 2.0 * energy(&band_filter(l2, sr, 5)));
}

/// Two 4 × 3 × 4 m rooms side by side, separated by a 0.2 m wall with or without a 1 m door.
fn two_rooms(door: bool) -> Scene {
    let mut mesh = TriangleMesh::default();
    let m = mesh.add_material(Material::with_absorption("wall", [0.2; 7], 0.2));
    let b = |mesh: &mut TriangleMesh, min: [f32; 3], max: [f32; 3]| mesh.push_box(Vec3::from(min), Vec3::from(max), m);
    b(&mut mesh, [-0.2, -0.2, -0.2], [8.4, 0.0, 4.2]); // floor
    b(&mut mesh, [-0.2, 3.0, -0.2], [8.4, 3.2, 4.2]); // ceiling
    b(&mut mesh, [-0.2, 0.0, -0.2], [0.0, 3.0, 4.2]);
    b(&mut mesh, [8.2, 0.0, -0.2], [8.4, 3.0, 4.2]);
    b(&mut mesh, [0.0, 0.0, -0.2], [8.2, 3.0, 0.0]);
    b(&mut mesh, [0.0, 0.0, 4.0], [8.2, 3.0, 4.2]);
    if door {
        b(&mut mesh, [4.0, 0.0, 0.0], [4.2, 3.0, 1.5]);
        b(&mut mesh, [4.0, 0.0, 2.5], [4.2, 3.0, 4.0]);
        b(&mut mesh, [4.0, 2.1, 1.5], [4.2, 3.0, 2.5]); // lintel
    } else {
        b(&mut mesh, [4.0, 0.0, 0.0], [4.2, 3.0, 4.0]);
    }
    Scene::from_mesh(mesh, SceneSource::Mesh, vec![]).unwrap()
}

/// A solid wall removes far more direct-plus-early energy (first 50 ms) than a wall with an open door.
#[test]
fn wall_attenuates_far_more_than_an_open_door() {
    let source = Vec3::new(2.0, 1.25, 2.0);
    let receiver = Vec3::new(6.2, 1.25, 2.0);
    let config = AcousticConfig::fast();
    let early = |scene: &Scene| {
        let rir = binaural_rir(scene, source, receiver, 90.0, 16_000, &config).unwrap();
        let n = (0.05 * 16_000.0) as usize;
        energy(&rir.left[..n]) + energy(&rir.right[..n])
    };
    let open = two_rooms(true);
    let closed = two_rooms(false);
    let field = AcousticField::trace(&open, source, &[receiver], &config).unwrap();
    assert!(field.direct(0).visible, "line of sight through the door");
    let (e_open, e_closed) = (early(&open), early(&closed));
    let db = 10.0 * (e_open / e_closed.max(1e-30)).log10();
    assert!(db >= 10.0, "open door {e_open}, wall {e_closed}: {db} dB");
}

/// Same seed ⇒ identical fields and RIR bytes with 1 and 2 threads; another seed ⇒ different.
#[test]
fn same_seed_gives_identical_bytes_with_one_and_two_threads() {
    let scene = Scene::shoebox([6.0, 3.0, 5.0], &[0.3]).unwrap();
    let source = Vec3::new(1.0, 1.25, 1.0);
    let receivers: Vec<Vec3> = (0..12).map(|i| Vec3::new(0.5 + 0.4 * i as f32, 1.25, 3.5)).collect();
    let config = AcousticConfig { num_rays: 3000, ..AcousticConfig::fast() };
    let run = |threads: usize, seed: u64| {
        let pool = rayon::ThreadPoolBuilder::new().num_threads(threads).build().unwrap();
        pool.install(|| {
            let c = AcousticConfig { seed, ..config.clone() };
            let field = AcousticField::trace(&scene, source, &receivers, &c).unwrap();
            let rirs: Vec<_> = (0..receivers.len()).map(|i| field.binaural_rir(i, 90.0, 16_000).unwrap()).collect();
            (field, rirs)
        })
    };
    let (f1, r1) = run(1, 5);
    let (f2, r2) = run(2, 5);
    assert_eq!(f1, f2);
    for (a, b) in r1.iter().zip(&r2) {
        let bytes = |v: &[f32]| v.iter().flat_map(|x| x.to_le_bytes()).collect::<Vec<u8>>();
        assert_eq!(bytes(&a.left), bytes(&b.left));
        assert_eq!(bytes(&a.right), bytes(&b.right));
    }
    let (f3, _) = run(2, 6);
    assert_ne!(f1.early(0), f3.early(0));
    // Left and right late reverberation are decorrelated.
    let (l, r) = (&r1[0].left[1600..], &r1[0].right[1600..]);
    let c = l.iter().zip(r).map(|(a, b)| *a as f64 * *b as f64).sum::<f64>() / (energy(l) * energy(r)).sqrt();
    assert!(c.abs() < 0.2, "interaural correlation of the late part {c}");
}

/// The per-receiver state stays within the documented budget (≤ 17 KB accurate, ≤ 14 KB fast), so an
/// mp3d-size field of 1 500 receivers stays far below 100 MB.
#[test]
fn memory_per_receiver_stays_within_budget() {
    let scene = Scene::shoebox([6.0, 3.0, 5.0], &[0.3]).unwrap();
    let receivers: Vec<Vec3> = (0..40).map(|i| Vec3::new(0.5 + 0.12 * i as f32, 1.25, 3.0)).collect();
    for (config, budget) in [(AcousticConfig::fast(), 14_000), (AcousticConfig::accurate(), 17_000)] {
        let config = AcousticConfig { num_rays: 256, ..config };
        let field = AcousticField::trace(&scene, Vec3::new(1.0, 1.5, 1.0), &receivers, &config).unwrap();
        let per = field.bytes() as f64 / receivers.len() as f64;
        assert!(per <= budget as f64 * 1.05, "{per} bytes per receiver");
        assert!(AcousticField::bytes_per_receiver(&config) <= budget);
        assert!(AcousticField::bytes_per_receiver(&config) * 1500 < 30_000_000);
    }
}

#[test]
fn bad_inputs_are_rejected_with_their_names() {
    let scene = Scene::shoebox([5.0, 3.0, 4.0], &[0.3]).unwrap();
    let c = AcousticConfig::fast();
    let ok = Vec3::new(1.0, 1.25, 1.0);
    #[track_caller]
    fn err<T: std::fmt::Debug>(r: avsim::Result<T>) -> String {
        match r {
            Ok(_) => panic!("expected an error"),
            Err(e) => e.to_string(),
        }
    }
    let e = err(binaural_rir(&scene, Vec3::new(f32::NAN, 1.0, 1.0), ok, 0.0, 16_000, &c));
    assert!(e.contains("source") && e.contains("NaN"), "{e}");
    let e = err(binaural_rir(&scene, ok, Vec3::new(9.0, 1.0, 1.0), 0.0, 16_000, &c));
    assert!(e.contains("receiver") && e.contains("outside"), "{e}");
    let e = err(binaural_rir(&scene, ok, Vec3::new(2.0, 1.0, 2.0), 0.0, 0, &c));
    assert!(e.contains("sample_rate_hz = 0"), "{e}");
    let e = err(binaural_rir(&scene, ok, Vec3::new(2.0, 1.0, 2.0), 0.0, 500_000, &c));
    assert!(e.contains("500000"), "{e}");
    let e = err(binaural_rir(&scene, ok, Vec3::new(2.0, 1.0, 2.0), f32::INFINITY, 16_000, &c));
    assert!(e.contains("yaw"), "{e}");
    let bad = AcousticConfig { early_ms: -1.0, ..c.clone() };
    let e = err(binaural_rir(&scene, ok, Vec3::new(2.0, 1.0, 2.0), 0.0, 16_000, &bad));
    assert!(e.contains("early_ms = -1"), "{e}");
    let e = AcousticField::trace(&scene, ok, &[], &c).unwrap_err().to_string();
    assert!(e.contains("receivers"), "{e}");
    let field = AcousticField::trace(&scene, ok, &[Vec3::new(2.0, 1.0, 2.0)], &c).unwrap();
    let e = field.binaural_rir(3, 0.0, 16_000).unwrap_err().to_string();
    assert!(e.contains("receiver = 3"), "{e}");
    // A source on the floor, and one inside a solid wall.
    let e = err(binaural_rir(&scene, Vec3::new(2.0, 0.0, 2.0), ok, 0.0, 16_000, &c));
    assert!(e.contains("source") && e.contains("surface"), "{e}");
    let rooms = two_rooms(false);
    let e = err(binaural_rir(&rooms, Vec3::new(4.1, 1.25, 2.0), ok, 0.0, 16_000, &c));
    assert!(e.contains("source") && e.contains("inside geometry"), "{e}");
}
