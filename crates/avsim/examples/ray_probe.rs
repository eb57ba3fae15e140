//! Casts 2M random rays and 100 depth frames in the box apartment; run under `time` to read the
//! CPU time (user) of the ray work on a busy machine: `cargo run --release -p avsim --features test-support --example ray_probe`.

use avsim::geometry::RayMesh;
use avsim::render::{render_into, CameraSpec};
use avsim::scene::{Scene, SceneSource};
use avsim::testing::{box_apartment, random_rays};
use avsim::Vec3;

/// CPU time (user + system) of the calling thread in seconds, from `/proc/thread-self/stat`
/// (10 ms resolution), so busy machines do not distort the figure.
fn cpu_seconds() -> f64 {
    let stat = std::fs::read_to_string("/proc/thread-self/stat").unwrap_or_default();
    let fields: Vec<&str> = stat.rsplit(')').next().unwrap_or("").split_whitespace().collect();
    let ticks = |i: usize| fields.get(i).and_then(|f| f.parse::<f64>().ok()).unwrap_or(0.0);
    (ticks(11) + ticks(12)) / 100.0
}

fn main() {
    let mesh = box_apartment(0, 7);
    let rays = RayMesh::new(&mesh).unwrap();
    let n = 200_000;
    let (origins, dirs) = random_rays(&mesh, n, 1);
    let mut out = vec![0.0f32; n];
    let (t0, c0) = (std::time::Instant::now(), cpu_seconds());
    let mut sum = 0.0;
    for _ in 0..10 {
        rays.cast_distances(&origins, &dirs, 1e9, 1, &mut out).unwrap();
        sum += out.iter().filter(|d| d.is_finite()).sum::<f32>();
    }
    let (random_s, random_cpu) = (t0.elapsed().as_secs_f64(), cpu_seconds() - c0);
    let scene = Scene::from_mesh(mesh, SceneSource::Mesh, vec![]).unwrap();
    let camera = CameraSpec::default();
    let mut depth = vec![0.0f32; camera.num_pixels()];
    let (t0, c0) = (std::time::Instant::now(), cpu_seconds());
    for i in 0..200 {
        let eye = Vec3::new(0.5 + (i * 7 % 23) as f32 * 0.5, 1.25, 0.5 + (i * 5 % 23) as f32 * 0.5);
        render_into(&scene, eye, 90.0 * (i % 4) as f32, &camera, Some(&mut depth), None).unwrap();
        sum += depth[100];
    }
    let (frames_s, frames_cpu) = (t0.elapsed().as_secs_f64(), cpu_seconds() - c0);
    // Build time of a ~12k-triangle mesh (17 apartments side by side).
    let mut big = box_apartment(1, 7);
    for i in 0..16u64 {
        let mut m = box_apartment(2 + i, 7);
        for p in &mut m.positions {
            p.x += 13.0 * (i % 4) as f32;
            p.z += 13.0 * (i / 4) as f32;
        }
        big.append(&m);
    }
    let c0 = cpu_seconds();
    for _ in 0..50 {
        sum += avsim::geometry::Bvh::build(&big.positions, &big.triangles).num_nodes() as f32;
    }
    let bvh_ms = (cpu_seconds() - c0) / 50.0 * 1e3;
    let c0 = cpu_seconds();
    for _ in 0..50 {
        sum += RayMesh::new(&big).map_or(0.0, |r| r.bvh().num_nodes() as f32);
    }
    let raymesh_ms = (cpu_seconds() - c0) / 50.0 * 1e3;
    println!(
        "build of {} triangles: BVH {bvh_ms:.2} ms, RayMesh (BVH + parry TriMesh) {raymesh_ms:.2} ms per CPU",
        big.num_triangles()
    );
    println!(
        "random rays: {:.2} Mrays/s per CPU second ({:.2} wall); depth 128x128: {:.0} frames/s per CPU second ({:.0} wall) [{sum}]",
        2e6 / random_cpu / 1e6,
        2e6 / random_s / 1e6,
        200.0 / frames_cpu,
        200.0 / frames_s
    );
}
