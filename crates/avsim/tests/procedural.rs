//! Procedural scenes: determinism, and validity over 100 seeds per preset checked independently of
//! the generator and of the graph builder (rays against the finished mesh).

use avsim::nav::{NavConfig, NavGraph};
use avsim::scene::procedural::{procedural_layout, Doorway, DOOR_HEIGHT_M};
use avsim::scene::{Preset, Scene};
use avsim::Vec3;

const AGENT_RADIUS_M: f32 = 0.2;
const AGENT_HEIGHT_M: f32 = 1.5;

fn mesh_bytes(scene: &Scene) -> Vec<u8> {
    let mut out = Vec::new();
    for p in &scene.mesh.positions {
        for c in p.to_array() {
            out.extend_from_slice(&c.to_le_bytes());
        }
    }
    for t in &scene.mesh.triangles {
        for i in t {
            out.extend_from_slice(&i.to_le_bytes());
        }
    }
    for m in &scene.mesh.triangle_materials {
        out.extend_from_slice(&m.to_le_bytes());
    }
    for m in &scene.mesh.materials {
        out.extend_from_slice(m.name.as_bytes());
    }
    out
}

#[test]
fn same_seed_gives_identical_mesh_bytes_and_different_seeds_differ() {
    for preset in [Preset::Replica, Preset::Mp3d] {
        let a = Scene::procedural(7, preset).unwrap();
        let b = Scene::procedural(7, preset).unwrap();
        assert_eq!(mesh_bytes(&a), mesh_bytes(&b));
        assert_eq!(a.rooms, b.rooms);
        let c = Scene::procedural(8, preset).unwrap();
        assert_ne!(mesh_bytes(&a), mesh_bytes(&c));
        assert_eq!(a.name(), format!("{}-7", preset.name()));
    }
    // The preset is part of the key.
    let r = Scene::procedural(3, Preset::Replica).unwrap();
    let m = Scene::procedural(3, Preset::Mp3d).unwrap();
    assert_ne!(mesh_bytes(&r), mesh_bytes(&m));
}

/// Measured clear width of a door: horizontal rays from its centre along the wall at 1 m height.
fn measured_width(scene: &Scene, door: &Doorway) -> f32 {
    let along = if door.wall_normal_axis == 0 { Vec3::Z } else { Vec3::X };
    let o = door.center + Vec3::Y;
    let left = scene.rays.cast(o, along, 5.0).map_or(5.0, |h| h.distance);
    let right = scene.rays.cast(o, -along, 5.0).map_or(5.0, |h| h.distance);
    left + right
}

/// Independent clearance check: nothing within the agent's radius around the node at three heights
/// (8 horizontal rays each), nothing above the node up to the agent's height.
fn assert_body_clear(scene: &Scene, p: Vec3, what: &str) {
    let up = scene.rays.cast(p + Vec3::Y * 0.01, Vec3::Y, AGENT_HEIGHT_M);
    assert!(up.is_none(), "{what}: something {:?} m above node {p:?}", up.map(|h| h.distance));
    for h in [0.1, 0.75, 1.4] {
        for k in 0..8 {
            let a = k as f32 * std::f32::consts::FRAC_PI_4;
            let dir = Vec3::new(a.cos(), 0.0, a.sin());
            if let Some(hit) = scene.rays.cast(p + Vec3::Y * h, dir, AGENT_RADIUS_M) {
                panic!("{what}: obstacle {} m from node {p:?} at height {h} towards {dir:?}", hit.distance);
            }
        }
    }
}

/// Seeds checked per preset: 100, or `AVSIM_PROCEDURAL_SEEDS` for a longer soak.
fn seed_count() -> u64 {
    std::env::var("AVSIM_PROCEDURAL_SEEDS").ok().and_then(|s| s.parse().ok()).unwrap_or(100)
}

fn check_preset(preset: Preset, rooms: [usize; 2], area: [f32; 2]) {
    let spacing = preset.grid_spacing_m();
    for seed in 0..seed_count() {
        let what = format!("{} seed {seed}", preset.name());
        let (scene, doors) = procedural_layout(seed, preset).unwrap();
        let n = scene.rooms.len();
        assert!((rooms[0]..=rooms[1]).contains(&n), "{what}: {n} rooms");
        let total: f32 = scene.rooms.iter().map(|r| r.area_m2()).sum();
        assert!((area[0]..=area[1]).contains(&total), "{what}: floor area {total} m²");
        for r in &scene.rooms {
            assert!((2.4..=3.0 + 1e-4).contains(&r.ceiling_height_m), "{what}: ceiling {}", r.ceiling_height_m);
        }
        if n > 1 {
            assert!(doors.len() >= n - 1, "{what}: {} doors for {n} rooms", doors.len());
        }
        for d in &doors {
            let w = measured_width(&scene, d);
            assert!((0.9 - 1e-3..=1.2 + 1e-3).contains(&w), "{what}: door at {:?} is {w} m wide", d.center);
            assert!((w - d.width_m).abs() < 1e-3, "{what}: door {w} m, declared {} m", d.width_m);
        }

        let graph = NavGraph::build(&scene, &NavConfig::with_spacing(spacing)).unwrap();
        let positions = graph.positions();
        // One connected graph.
        let dist = graph.geodesic_distances(0).unwrap();
        assert!(dist.iter().all(|d| d.is_finite()), "{what}: graph not connected");
        // Every room holds a node, and every door has a node in its opening.
        for (i, r) in scene.rooms.iter().enumerate() {
            let inside = positions
                .iter()
                .any(|p| p.x > r.min_xz[0] && p.x < r.max_xz[0] && p.z > r.min_xz[1] && p.z < r.max_xz[1]);
            assert!(inside, "{what}: no node in room {i} ({:?})", r.kind);
        }
        for d in &doors {
            let at = positions.iter().any(|p| (*p - d.center).length() < 1e-3);
            assert!(at, "{what}: no node in the door at {:?}", d.center);
        }
        // No node inside furniture or walls; seen from just under the door lintels (above all
        // furniture), the node's floor is the first surface (no wardrobe hides the node inside it).
        for &p in positions {
            assert_body_clear(&scene, p, &what);
            let top = Vec3::new(p.x, DOOR_HEIGHT_M - 0.05, p.z);
            let hit = scene.rays.cast(top, -Vec3::Y, DOOR_HEIGHT_M);
            let floor_y = hit.map(|h| top.y - h.distance);
            assert!(floor_y.is_some_and(|y| (y - p.y).abs() < 1e-3), "{what}: node {p:?} is under {floor_y:?}");
        }
        // No edge through a wall or furniture, at knee and chest height.
        for [a, b] in graph.edges() {
            let (pa, pb) = (positions[a as usize], positions[b as usize]);
            for h in [0.4, 1.2] {
                let lift = Vec3::Y * h;
                assert!(!scene.rays.occluded(pa + lift, pb + lift, 0.0), "{what}: edge {pa:?}–{pb:?} hits at {h} m");
            }
        }
    }
}

#[test]
fn replica_scenes_are_valid_for_100_seeds() {
    check_preset(Preset::Replica, [1, 6], [10.0, 150.0]);
}

#[test]
fn mp3d_scenes_are_valid_for_100_seeds() {
    check_preset(Preset::Mp3d, [4, 30], [50.0, 1500.0]);
}

#[test]
fn rooms_get_materials_of_their_kind() {
    use avsim::scene::RoomKind;
    let mut seen_tile_bathroom = false;
    for seed in 0..20 {
        let scene = Scene::procedural(seed, Preset::Mp3d).unwrap();
        for r in &scene.rooms {
            // The floor material under the room's centre.
            let c = Vec3::new(0.5 * (r.min_xz[0] + r.max_xz[0]), 0.5, 0.5 * (r.min_xz[1] + r.max_xz[1]));
            let floor = floor_material(&scene, c);
            let expected = match r.kind {
                RoomKind::Bathroom | RoomKind::Kitchen => "tile",
                RoomKind::LivingRoom | RoomKind::Bedroom | RoomKind::Office => "carpet",
                RoomKind::DiningRoom | RoomKind::Hallway => "wood_floor",
                RoomKind::Empty => "concrete",
            };
            if let Some(floor) = floor {
                assert_eq!(floor, expected, "seed {seed} {:?}", r.kind);
                seen_tile_bathroom |= r.kind == RoomKind::Bathroom;
            }
        }
    }
    assert!(seen_tile_bathroom);
}

/// Material name of the first upward-facing floor triangle under `p` (None if furniture is there).
fn floor_material(scene: &Scene, p: Vec3) -> Option<String> {
    use parry3d::query::{Ray, RayCast};
    let ray = Ray::new(p, -Vec3::Y);
    let hit = scene.rays.trimesh().cast_local_ray_and_get_normal(&ray, 1.0, false)?;
    if hit.time_of_impact < 0.5 - 1e-4 {
        return None;
    }
    let m = scene.mesh.triangle_materials[hit.subshape as usize];
    Some(scene.mesh.materials[m as usize].name.clone())
}
