//! Procedural homes reverberate like furnished rooms: the 1 kHz Schroeder T30 of replica-preset
//! homes lies where measured furnished apartment rooms do (≈ 0.3–0.8 s). With hard floors and
//! plaster ceilings in every dry room the median over these seeds was 1.12 s.

use avsim::acoustics::bands::band_filter;
use avsim::acoustics::metrics::schroeder_rt60;
use avsim::acoustics::{AcousticConfig, AcousticField};
use avsim::scene::{Preset, Scene};
use avsim::Vec3;

/// T30 (s) at 1 kHz, left ear at 16 kHz, of up to three source/receiver pairs per room of a
/// replica home: the source 0.3 of the way across the room at 1.5 m, receivers elsewhere at 1.2 m.
fn home_t30s(seed: u64) -> Vec<f32> {
    let scene = Scene::procedural(seed, Preset::Replica).unwrap();
    let config = AcousticConfig::fast();
    let mut out = Vec::new();
    for room in &scene.rooms {
        let at = |fx: f32, fz: f32, h: f32| {
            Vec3::new(
                room.min_xz[0] + fx * (room.max_xz[0] - room.min_xz[0]),
                room.floor_y + h,
                room.min_xz[1] + fz * (room.max_xz[1] - room.min_xz[1]),
            )
        };
        let source = at(0.3, 0.35, 1.5);
        let receivers = [at(0.7, 0.65, 1.2), at(0.6, 0.3, 1.2), at(0.35, 0.75, 1.2)];
        let Ok(field) = AcousticField::trace(&scene, source, &receivers, &config) else { continue };
        for r in 0..receivers.len() {
            let rir = field.binaural_rir(r, 0.0, 16_000).unwrap();
            if let Ok(t) = schroeder_rt60(&band_filter(&rir.left, 16_000, 3), 16_000, 30.0) {
                out.push(t);
            }
        }
    }
    out
}

/// Median over ten homes, every room, three pairs per room (fast config) lies in 0.3–1.0 s.
#[test]
fn replica_homes_have_furnished_room_decay_times() {
    let mut all = Vec::new();
    for seed in 0..10 {
        let mut t = home_t30s(seed);
        t.sort_by(f32::total_cmp);
        eprintln!(
            "seed {seed}: {} pairs, median T30 {:.2} s, range {:.2}–{:.2}",
            t.len(),
            t[t.len() / 2],
            t[0],
            t[t.len() - 1]
        );
        all.extend(t);
    }
    assert!(all.len() >= 30, "only {} pairs measured", all.len());
    all.sort_by(f32::total_cmp);
    let median = all[all.len() / 2];
    eprintln!("all seeds: {} pairs, median T30 at 1 kHz {median:.2} s", all.len());
    assert!((0.3..=1.0).contains(&median), "median 1 kHz T30 {median:.2} s, furnished homes 0.3–1.0 s");
}
