//! Navigation graph on hand-made scenes: node counts, distances around walls, oracle counts, errors.

use avsim::geometry::{Material, TriangleMesh};
use avsim::nav::{Action, Heading, NavConfig, NavGraph};
use avsim::scene::{Scene, SceneSource};
use avsim::{Error, Vec3};

/// A closed box room `[0, x] × [0, 3] × [0, z]` with the given extra boxes inside.
fn room_with(x: f32, z: f32, boxes: &[(Vec3, Vec3)]) -> Scene {
    let shoebox = Scene::shoebox([x, 3.0, z], &[0.1]).unwrap();
    let mut mesh = shoebox.mesh.clone();
    let m = mesh.add_material(Material::from_color("wall", [0.5; 3]));
    for &(a, b) in boxes {
        mesh.push_box(a, b, m);
    }
    Scene::from_mesh(mesh, SceneSource::Mesh, vec![]).unwrap()
}

/// 6 m × 4 m room, a 0.1 m wall at x = 3 with a 1 m door for z in [1.5, 2.5] (lintel at 2.1 m).
fn two_rooms_with_door() -> Scene {
    room_with(
        6.0,
        4.0,
        &[
            (Vec3::new(2.95, 0.0, 0.0), Vec3::new(3.05, 3.0, 1.5)),
            (Vec3::new(2.95, 0.0, 2.5), Vec3::new(3.05, 3.0, 4.0)),
            (Vec3::new(2.95, 2.1, 1.5), Vec3::new(3.05, 3.0, 2.5)),
        ],
    )
}

fn node_at(g: &NavGraph, x: f32, z: f32) -> u32 {
    let n = g.nearest_node(Vec3::new(x, 0.0, z)).unwrap();
    let p = g.position(n).unwrap();
    assert!((p.x - x).abs() < 1e-4 && (p.z - z).abs() < 1e-4, "no node at ({x}, {z}); nearest {p:?}");
    n
}

#[test]
fn shoebox_node_count_matches_the_room_size() {
    let scene = Scene::shoebox([4.0, 3.0, 5.0], &[0.2]).unwrap();
    // Lattice points at multiples of the spacing farther than 0.2 m from every wall.
    let g = NavGraph::build(&scene, &NavConfig::with_spacing(0.5)).unwrap();
    assert_eq!(g.num_nodes(), 7 * 9);
    assert_eq!(g.edges().len(), 6 * 9 + 7 * 8);
    for p in g.positions() {
        assert!(p.y.abs() < 1e-5, "floor at y = 0, got {p:?}");
    }
    let g = NavGraph::build(&scene, &NavConfig::with_spacing(1.0)).unwrap();
    assert_eq!(g.num_nodes(), 3 * 4);
    // A bigger body needs more room: radius 0.6 excludes the rows at 0.5 m from the walls.
    let fat = NavConfig { agent_radius_m: 0.6, ..NavConfig::with_spacing(0.5) };
    assert_eq!(NavGraph::build(&scene, &fat).unwrap().num_nodes(), 5 * 7);
}

#[test]
fn distances_go_around_the_wall_through_the_door() {
    let scene = two_rooms_with_door();
    let g = NavGraph::build(&scene, &NavConfig::with_spacing(0.5)).unwrap();
    // 5×7 nodes per side plus the one in the doorway (z = 2.0; at z = 1.5 and 2.5 the jambs touch).
    assert_eq!(g.num_nodes(), 2 * 5 * 7 + 1);
    let door = node_at(&g, 3.0, 2.0);
    let (a, b) = (node_at(&g, 2.5, 0.5), node_at(&g, 3.5, 0.5));
    // Hand-computed: up 1.5 m to the door row, 1 m through the door, down 1.5 m.
    assert!((g.geodesic_distance(a, b).unwrap() - 4.0).abs() < 1e-5);
    let d = g.geodesic_distances(door).unwrap();
    assert!((d[a as usize] - 2.0).abs() < 1e-5);
    let far = node_at(&g, 0.5, 3.5);
    assert!((d[far as usize] - (2.5 + 1.5)).abs() < 1e-5);
    // Straight through the door.
    let (west, east) = (node_at(&g, 0.5, 2.0), node_at(&g, 5.5, 2.0));
    assert!((g.geodesic_distance(west, east).unwrap() - 5.0).abs() < 1e-5);
    // No edge crosses the wall except through the door.
    for [p, q] in g.edges() {
        let (p, q) = (g.position(p).unwrap(), g.position(q).unwrap());
        if (p.x - 3.0) * (q.x - 3.0) <= 0.0 && p.x != q.x {
            assert!((p.z - 2.0).abs() < 1e-5, "edge through the wall at z = {}", p.z);
        }
    }
}

#[test]
fn oracle_counts_turns_forwards_and_stop() {
    let scene = two_rooms_with_door();
    let g = NavGraph::build(&scene, &NavConfig::with_spacing(0.5)).unwrap();
    let (start, goal) = (node_at(&g, 0.5, 2.0), node_at(&g, 3.5, 2.0));
    let east = Heading::from_yaw_deg(270.0).unwrap();
    let west = Heading::from_yaw_deg(90.0).unwrap();
    let north = Heading::from_yaw_deg(0.0).unwrap();
    assert_eq!(g.oracle_action_count(start, east, goal).unwrap(), Some(6 + 1));
    assert_eq!(g.oracle_action_count(start, west, goal).unwrap(), Some(2 + 6 + 1));
    assert_eq!(g.oracle_action_count(start, north, goal).unwrap(), Some(1 + 6 + 1));
    // Around the wall: from (2.5, 0.5) facing −z to (3.5, 0.5): turn round (2), 3 up, turn (1),
    // 2 across, turn (1), 3 down, stop.
    let (a, b) = (node_at(&g, 2.5, 0.5), node_at(&g, 3.5, 0.5));
    assert_eq!(g.oracle_action_count(a, north, b).unwrap(), Some(2 + 3 + 1 + 2 + 1 + 3 + 1));
    // Following the table's next actions walks an optimal path.
    let table = g.oracle_table(b).unwrap();
    let (mut node, mut heading, mut count) = (a, north, 0);
    loop {
        count += 1;
        match table.next_action(&g, node, heading).unwrap() {
            Action::Stop => break,
            Action::MoveForward => node = g.neighbor(node, heading).unwrap(),
            Action::TurnLeft => heading = heading.turn_left(),
            Action::TurnRight => heading = heading.turn_right(),
        }
    }
    assert_eq!((node, count), (b, 13));
}

#[test]
fn furniture_blocks_nodes_and_edges() {
    // A 0.8 m cube in the middle of a 4 × 4 room removes the nodes within 0.2 m of it.
    let scene = room_with(4.0, 4.0, &[(Vec3::new(1.6, 0.0, 1.6), Vec3::new(2.4, 1.0, 2.4))]);
    let g = NavGraph::build(&scene, &NavConfig::with_spacing(0.5)).unwrap();
    // 7×7 lattice minus the 3×3 nodes at 1.5..2.5 (all within 0.2 m of the cube or inside it).
    assert_eq!(g.num_nodes(), 49 - 9);
    let (a, b) = (node_at(&g, 1.0, 2.0), node_at(&g, 3.0, 2.0));
    // Around the cube along z = 1.0 (the row at z = 1.5 is 0.1 m from it): 1 m + 2 m + 1 m.
    assert!((g.geodesic_distance(a, b).unwrap() - 4.0).abs() < 1e-5);
}

#[test]
fn a_table_top_is_not_walkable_and_under_it_is_blocked() {
    // A 2 × 2 m table top at 0.75 m on a thin pedestal: the body collides with the top.
    let scene = room_with(
        5.0,
        5.0,
        &[
            (Vec3::new(1.5, 0.72, 1.5), Vec3::new(3.5, 0.76, 3.5)),
            (Vec3::new(2.4, 0.0, 2.4), Vec3::new(2.6, 0.72, 2.6)),
        ],
    );
    let g = NavGraph::build(&scene, &NavConfig::with_spacing(0.5)).unwrap();
    for p in g.positions() {
        assert!(p.y.abs() < 1e-5, "node on the table top at {p:?}");
        let under = p.x > 1.3 && p.x < 3.7 && p.z > 1.3 && p.z < 3.7;
        assert!(!under, "node under the table at {p:?}");
    }
}

#[test]
fn a_mesh_without_floor_has_no_walkable_floor() {
    let mut mesh = TriangleMesh::default();
    let m = mesh.add_material(Material::from_color("wall", [0.5; 3]));
    let v = Vec3::new;
    mesh.push_quad(v(0.0, 0.0, 0.0), v(4.0, 0.0, 0.0), v(4.0, 3.0, 0.0), v(0.0, 3.0, 0.0), m);
    let scene = Scene::from_mesh(mesh, SceneSource::Mesh, vec![]).unwrap();
    let err = NavGraph::build(&scene, &NavConfig::default()).unwrap_err();
    assert!(matches!(err, Error::NoWalkableFloor(_)), "{err}");
    // A floor too low under a ceiling (1 m of room) is not walkable either.
    let low = Scene::shoebox([4.0, 1.0, 4.0], &[0.1]).unwrap();
    assert!(matches!(NavGraph::build(&low, &NavConfig::default()), Err(Error::NoWalkableFloor(_))));
}

#[test]
fn bad_spacing_is_rejected_naming_it() {
    let scene = Scene::shoebox([4.0, 3.0, 5.0], &[0.2]).unwrap();
    for bad in [0.0, -1.0, f32::NAN, f32::INFINITY] {
        let e = NavGraph::build(&scene, &NavConfig::with_spacing(bad)).unwrap_err().to_string();
        assert!(e.contains("spacing"), "{e}");
    }
    let e = NavGraph::build(&scene, &NavConfig { agent_radius_m: -0.2, ..NavConfig::default() }).unwrap_err();
    assert!(e.to_string().contains("agent_radius"), "{e}");
}

#[test]
fn two_storeys_give_two_levels_and_separate_components_on_request() {
    // Ground floor room [0,4]×[0,3]×[0,4] with a 0.2 m slab on top carrying an open upper floor.
    let mut mesh = Scene::shoebox([4.0, 3.0, 4.0], &[0.1]).unwrap().mesh.clone();
    let m = mesh.add_material(Material::from_color("slab", [0.5; 3]));
    mesh.push_box(Vec3::new(0.0, 3.0, 0.0), Vec3::new(4.0, 3.2, 4.0), m);
    let scene = Scene::from_mesh(mesh, SceneSource::Mesh, vec![]).unwrap();
    let largest = NavGraph::build(&scene, &NavConfig::with_spacing(0.5)).unwrap();
    let both =
        NavGraph::build(&scene, &NavConfig { min_component_nodes: Some(10), ..NavConfig::with_spacing(0.5) }).unwrap();
    // Upstairs: open space over the 9×9 lattice points of the slab (nothing to collide with);
    // downstairs 7×7.
    assert_eq!(largest.num_nodes(), 81);
    assert_eq!(both.num_nodes(), 81 + 49);
    let low = both.positions().iter().filter(|p| p.y.abs() < 1e-4).count();
    assert_eq!(low, 49);
}
