//! Acoustics benchmarks: one source → every receiver of a 150 m² apartment-like floor (fast and
//! accurate presets), and binaural synthesis per (receiver, heading) at 16 and 44.1 kHz.
//! Run: `cargo bench -p avsim --bench acoustics`.

use avsim::acoustics::{AcousticConfig, AcousticField};
use avsim::geometry::{MaterialKind, TriangleMesh};
use avsim::scene::{Scene, SceneSource};
use avsim::Vec3;
use criterion::{criterion_group, criterion_main, Criterion};
use std::hint::black_box;
use std::time::Duration;

/// A 12.5 × 3 × 12 m floor (150 m²) split into four rooms by two walls with 1 m doors, plastered
/// walls, wooden floor, gypsum ceiling.
fn apartment() -> Scene {
    let mut mesh = TriangleMesh::default();
    let wall = mesh.add_material(MaterialKind::Plaster.material());
    let floor = mesh.add_material(MaterialKind::WoodFloor.material());
    let ceiling = mesh.add_material(MaterialKind::PaintedGypsum.material());
    let (x, y, z, t) = (12.5f32, 3.0f32, 12.0f32, 0.2f32);
    let v = Vec3::new;
    mesh.push_box(v(-t, -t, -t), v(x + t, 0.0, z + t), floor);
    mesh.push_box(v(-t, y, -t), v(x + t, y + t, z + t), ceiling);
    mesh.push_box(v(-t, 0.0, -t), v(0.0, y, z + t), wall);
    mesh.push_box(v(x, 0.0, -t), v(x + t, y, z + t), wall);
    mesh.push_box(v(0.0, 0.0, -t), v(x, y, 0.0), wall);
    mesh.push_box(v(0.0, 0.0, z), v(x, y, z + t), wall);
    // Wall along z at x = 6 with a door at z ∈ [2, 3] and another at z ∈ [8, 9].
    mesh.push_box(v(6.0, 0.0, 0.0), v(6.1, y, 2.0), wall);
    mesh.push_box(v(6.0, 0.0, 3.0), v(6.1, y, 8.0), wall);
    mesh.push_box(v(6.0, 0.0, 9.0), v(6.1, y, z), wall);
    // Wall along x at z = 6 with a door at x ∈ [3, 4] and one at x ∈ [9, 10].
    mesh.push_box(v(0.0, 0.0, 6.0), v(3.0, y, 6.1), wall);
    mesh.push_box(v(4.0, 0.0, 6.0), v(6.0, y, 6.1), wall);
    mesh.push_box(v(6.1, 0.0, 6.0), v(9.0, y, 6.1), wall);
    mesh.push_box(v(10.0, 0.0, 6.0), v(x, y, 6.1), wall);
    Scene::from_mesh(mesh, SceneSource::Mesh, vec![]).expect("valid mesh")
}

/// Ear-height receivers on a 0.5 m grid (cell centres), skipping the walls: ≈ 600 points.
fn receivers() -> Vec<Vec3> {
    let mut r = Vec::new();
    for i in 0..25 {
        for j in 0..24 {
            let p = Vec3::new(0.25 + 0.5 * i as f32, 1.25, 0.25 + 0.5 * j as f32);
            if (p.x - 6.05).abs() > 0.2 && (p.z - 6.05).abs() > 0.2 {
                r.push(p);
            }
        }
    }
    r
}

fn bench(c: &mut Criterion) {
    let scene = apartment();
    let receivers = receivers();
    let source = Vec3::new(2.0, 1.25, 2.5);
    let mut group = c.benchmark_group("acoustics");
    group.sample_size(10).measurement_time(Duration::from_secs(4)).warm_up_time(Duration::from_secs(1));
    group.bench_function(format!("trace_fast_150m2_{}_receivers", receivers.len()), |b| {
        b.iter(|| black_box(AcousticField::trace(&scene, source, &receivers, &AcousticConfig::fast()).expect("trace")))
    });
    group.bench_function(format!("trace_accurate_150m2_{}_receivers", receivers.len()), |b| {
        b.iter(|| {
            black_box(AcousticField::trace(&scene, source, &receivers, &AcousticConfig::accurate()).expect("trace"))
        })
    });
    let field = AcousticField::trace(&scene, source, &receivers, &AcousticConfig::fast()).expect("trace");
    for rate in [16_000u32, 44_100] {
        let mut k = 0usize;
        group.bench_function(format!("binaural_rir_fast_{rate}hz"), |b| {
            b.iter(|| {
                k += 1;
                black_box(field.binaural_rir(k % receivers.len(), (k % 4) as f32 * 90.0, rate).expect("rir"))
            })
        });
    }
    group.finish();
}

criterion_group!(benches, bench);
criterion_main!(benches);
