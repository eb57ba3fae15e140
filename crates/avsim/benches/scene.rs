//! Scene generation and navigation-graph build times: `cargo bench -p avsim --bench scene`.

use avsim::nav::{NavConfig, NavGraph};
use avsim::scene::{Preset, Scene};
use criterion::{criterion_group, criterion_main, Criterion};
use std::hint::black_box;
use std::time::Duration;

fn generation(c: &mut Criterion) {
    let mut group = c.benchmark_group("scene");
    group.sample_size(20).warm_up_time(Duration::from_millis(500)).measurement_time(Duration::from_secs(3));
    for preset in [Preset::Replica, Preset::Mp3d] {
        // Cycle over seeds so the figure is a mean over layouts, not one lucky plan.
        let mut seed = 0u64;
        group.bench_function(format!("procedural/{}", preset.name()), |b| {
            b.iter(|| {
                seed = (seed + 1) % 50;
                black_box(Scene::procedural(seed, preset).unwrap())
            })
        });
        let scenes: Vec<Scene> = (0..10).map(|s| Scene::procedural(s, preset).unwrap()).collect();
        let config = NavConfig::for_preset(preset);
        let mut i = 0usize;
        group.bench_function(format!("nav_graph/{}", preset.name()), |b| {
            b.iter(|| {
                i = (i + 1) % scenes.len();
                black_box(NavGraph::build(&scenes[i], &config).unwrap())
            })
        });
    }
    group.finish();
}

criterion_group!(benches, generation);
criterion_main!(benches);
