use avsim::nav::{NavConfig, NavGraph};
use avsim::scene::procedural::procedural_layout;
use avsim::scene::Preset;
fn main() {
    let seed: u64 = std::env::args().nth(1).unwrap().parse().unwrap();
    let (scene, doors) = procedural_layout(seed, Preset::Replica).unwrap();
    for r in &scene.rooms {
        println!("{:?}", r);
    }
    for d in &doors {
        println!("{:?}", d);
    }
    let g = NavGraph::build(&scene, &NavConfig::with_spacing(0.5)).unwrap();
    println!("nodes {}", g.num_nodes());
    for p in g.positions() {
        print!("({},{}) ", p.x, p.z);
    }
    println!();
    println!("bounds {:?}", scene.bounds);
}
