//! Rendering and ray benchmarks, single-threaded.
//!
//! `cargo bench -p avsim --features test-support --bench render -- --warm-up-time 1 --measurement-time 3`
//!
//! Scenes: the 12 m × 12 m box apartment (`testing::box_apartment`, ~42 furniture boxes)
//! and a 6 × 3 × 8 m shoebox. Poses are spread over the apartment's floor at ear height.

use avsim::cache::SharedCache;
use avsim::geometry::{Bvh, RayMesh};
use avsim::render::{render_into, CameraSpec, Frame, Sensors};
use avsim::scene::{Scene, SceneSource};
use avsim::testing::{box_apartment, random_rays};
use avsim::Vec3;
use criterion::{criterion_group, criterion_main, Criterion, Throughput};
use std::hint::black_box;
use std::sync::Arc;

fn poses(n: usize) -> Vec<(Vec3, f32)> {
    // A deterministic walk over the apartment's rooms at 1.25 m, four headings.
    (0..n)
        .map(|i| {
            let x = 0.5 + (i * 7 % 23) as f32 * 0.5;
            let z = 0.5 + (i * 5 % 23) as f32 * 0.5;
            (Vec3::new(x, 1.25, z), 90.0 * (i % 4) as f32)
        })
        .collect()
}

fn bench_depth(c: &mut Criterion) {
    let apartment = Scene::from_mesh(box_apartment(0, 7), SceneSource::Mesh, vec![]).unwrap();
    let shoebox = Scene::shoebox([6.0, 3.0, 8.0], &[0.2]).unwrap();
    let poses = poses(64);
    let mut group = c.benchmark_group("depth");
    for (scene_name, scene) in [("apartment", &apartment), ("shoebox", &shoebox)] {
        for size in [128u32, 64] {
            let camera = CameraSpec::new(size, size, 90.0).unwrap();
            let mut depth = vec![0.0f32; camera.num_pixels()];
            group.throughput(Throughput::Elements(1));
            let mut k = 0;
            group.bench_function(format!("{scene_name}/{size}x{size}/uncached"), |b| {
                b.iter(|| {
                    let (eye, yaw) = poses[k % poses.len()];
                    k += 1;
                    render_into(scene, eye, yaw, &camera, Some(&mut depth), None).unwrap();
                    black_box(&depth);
                })
            });
        }
    }
    let camera = CameraSpec::default();
    let mut rgb = vec![0u8; camera.num_pixels() * 3];
    let mut depth = vec![0.0f32; camera.num_pixels()];
    let mut k = 0;
    group.bench_function("apartment/128x128/uncached_depth_rgb", |b| {
        b.iter(|| {
            let (eye, yaw) = poses[k % poses.len()];
            k += 1;
            render_into(&apartment, eye, yaw, &camera, Some(&mut depth), Some(&mut rgb)).unwrap();
            black_box(&rgb);
        })
    });
    // Cached: lookup + copy into the observation buffer.
    let cache: SharedCache<(usize, CameraSpec, Sensors), Frame> =
        SharedCache::weighted(1024, usize::MAX, Frame::bytes).unwrap();
    for (i, &(eye, yaw)) in poses.iter().enumerate() {
        let frame = avsim::render::render(&apartment, eye, yaw, &camera, Sensors::DEPTH).unwrap();
        cache.insert((i, camera.clone(), Sensors::DEPTH), Arc::new(frame));
    }
    let mut k = 0;
    group.bench_function("apartment/128x128/cached", |b| {
        b.iter(|| {
            let key = (k % poses.len(), camera.clone(), Sensors::DEPTH);
            k += 1;
            let frame: Arc<Frame> = cache.get(&key).unwrap();
            if let Some(d) = &frame.depth {
                depth.copy_from_slice(d);
            }
            black_box(&depth);
        })
    });
    group.finish();
}

fn bench_build(c: &mut Criterion) {
    let mesh = box_apartment(0, 7);
    let mut big = box_apartment(1, 7);
    for i in 0..16 {
        let mut m = box_apartment(2 + i, 7);
        for p in &mut m.positions {
            p.x += 13.0 * (i % 4) as f32;
            p.z += 13.0 * (i / 4) as f32;
        }
        big.append(&m);
    }
    let mut group = c.benchmark_group("build");
    for (name, m) in [("apartment", &mesh), ("17_apartments", &big)] {
        group.bench_function(format!("bvh/{name}_{}tris", m.num_triangles()), |b| {
            b.iter(|| black_box(Bvh::build(&m.positions, &m.triangles)))
        });
        group.bench_function(format!("raymesh/{name}_{}tris", m.num_triangles()), |b| {
            b.iter(|| black_box(RayMesh::new(m).unwrap()))
        });
    }
    group.finish();
}

fn bench_rays(c: &mut Criterion) {
    let mesh = box_apartment(0, 7);
    let rays = RayMesh::new(&mesh).unwrap();
    let n = 100_000;
    let (origins, dirs) = random_rays(&mesh, n, 1);
    let mut out = vec![0.0f32; n];
    let mut group = c.benchmark_group("rays");
    group.throughput(Throughput::Elements(n as u64));
    group.bench_function("apartment/random_100k", |bch| {
        bch.iter(|| rays.cast_distances(&origins, &dirs, f32::INFINITY, 1, &mut out).unwrap())
    });
    group.finish();
}

criterion_group!(benches, bench_depth, bench_build, bench_rays);
criterion_main!(benches);
