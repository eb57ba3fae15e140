//! The per-step cost of AV-WaN's maps (`docs/ARCHITECTURE.md`, "Maps and waypoints"): projecting a
//! 128 × 128 depth frame, one whole map update, the three observation writes, and one planner query
//! across a walled map. `cargo bench -p avsim --bench maps`.

use avsim::maps::{write_action_map, AgentMaps, EgoMap, EgoProjector, MapPose, MapSizes, Planner};
use avsim::math::Vec3;
use avsim::render::{render, CameraSpec, Sensors};
use avsim::scene::Scene;
use criterion::{criterion_group, criterion_main, Criterion};
use std::hint::black_box;

fn bench_maps(c: &mut Criterion) {
    let scene = Scene::shoebox([6.0, 3.0, 8.0], &[0.3]).expect("shoebox");
    let camera = CameraSpec::new(128, 128, 90.0).expect("camera");
    let eye = Vec3::new(3.0, 1.25, 4.0);
    let depth = render(&scene, eye, 0.0, &camera, Sensors::DEPTH).expect("renders").depth.expect("depth");
    let projector = EgoProjector::new(&camera, 1.25).expect("projector");
    let sizes = MapSizes::for_spacing(0.5).expect("sizes");
    let mut group = c.benchmark_group("maps");
    let mut ego = EgoMap::new();
    group.bench_function("ego_projection/128x128", |b| b.iter(|| projector.project(black_box(&depth), &mut ego)));
    let mut maps = AgentMaps::new(sizes, projector.clone());
    let mut turns = 0u8;
    group.bench_function("update/128x128", |b| {
        b.iter(|| {
            turns = (turns + 1) % 4;
            maps.set_pose(0, 0, turns);
            maps.observe(black_box(&depth), 0.5)
        })
    });
    let mut geometric = vec![0u8; sizes.geometric_crop * sizes.geometric_crop * 2];
    let mut acoustic = vec![0.0f32; sizes.acoustic_crop * sizes.acoustic_crop];
    let mut action = vec![0u8; 81];
    group.bench_function("observations/replica", |b| {
        b.iter(|| {
            maps.geometric.write_egocentric(maps.pose, sizes.geometric_crop, &mut geometric);
            maps.acoustic.write_egocentric(maps.pose, sizes.acoustic_crop, &mut acoustic);
            write_action_map(&maps.geometric, maps.pose, sizes.stride, &mut action);
        })
    });
    // A waypoint four nodes behind the agent in the room's map: the search walks round the agent.
    let mut planner = Planner::new(sizes.internal, sizes.stride);
    let pose = MapPose { row: sizes.origin(), col: sizes.origin(), turns: 0 };
    let goal = (sizes.origin() + 20, sizes.origin());
    group.bench_function("plan/4_nodes_behind", |b| b.iter(|| planner.plan(&maps.geometric, pose, black_box(goal))));
    group.finish();
}

criterion_group!(benches, bench_maps);
criterion_main!(benches);
