//! AV-WaN's maps from frames our renderer draws: the ego-map of a known wall, and the geometric map
//! of a shoebox after a full turn.

use avsim::maps::{ego::EGO_SIZE, AgentMaps, EgoMap, EgoProjector, MapSizes};
use avsim::math::Vec3;
use avsim::nav::Heading;
use avsim::render::{render, CameraSpec, Sensors};
use avsim::scene::Scene;

const SENSOR_HEIGHT_M: f32 = 1.25;

fn depth(scene: &Scene, x: f32, z: f32, heading: Heading, camera: &CameraSpec) -> Vec<f32> {
    let eye = Vec3::new(x, SENSOR_HEIGHT_M, z);
    let frame = render(scene, eye, heading.yaw_deg(), camera, Sensors::DEPTH).expect("renders");
    frame.depth.expect("depth")
}

fn cells(ego: &EgoMap, channel: usize) -> Vec<(usize, usize)> {
    (0..EGO_SIZE).flat_map(|r| (0..EGO_SIZE).map(move |c| (r, c))).filter(|&(r, c)| ego.get(channel, r, c)).collect()
}

#[test]
fn a_wall_at_a_known_distance_fills_the_cells_at_that_distance() {
    // A 4 × 3 × 6 m room; the agent 1.05 m from the z = 0 wall, facing it (heading 0 faces −z),
    // then 1.05 m from the x = 4 wall facing it (heading 3 faces +x). At that distance a 90°
    // camera sees neither the floor (visible from 1.25 m on), the ceiling nor the side walls.
    let scene = Scene::shoebox([4.0, 3.0, 6.0], &[0.3]).unwrap();
    let camera = CameraSpec::new(64, 64, 90.0).unwrap();
    let projector = EgoProjector::new(&camera, SENSOR_HEIGHT_M).unwrap();
    for (x, z, heading) in [(2.0, 1.05, 0), (2.95, 3.0, 3)] {
        let mut ego = EgoMap::new();
        projector.project(&depth(&scene, x, z, Heading::new(heading).unwrap(), &camera), &mut ego).unwrap();
        // 1.05 m ahead is ego row 31 − 10.5 → 20; the pixel centres span ±0.98 · 1.05 m across,
        // columns 15 ± 10.3 → 4 … 25.
        let expect: Vec<(usize, usize)> = (4..=25).map(|c| (20, c)).collect();
        assert_eq!(cells(&ego, 0), expect, "obstacles, heading {heading}");
        assert_eq!(cells(&ego, 1), expect, "explored, heading {heading}");
    }
}

#[test]
fn the_geometric_map_of_a_shoebox_after_a_full_turn_is_the_room() {
    // A 3 × 3 m room; the agent at (1.45, 1.45) turns right four times. Its walls lie 1.45 m ahead
    // (z = 0) and to the left (x = 0), 1.55 m to the right (x = 3) and behind (z = 3): a point d
    // metres away lands ⌈10 d⌉ cells away, so in cells 15 and 16 from the agent's.
    let scene = Scene::shoebox([3.0, 3.0, 3.0], &[0.3]).unwrap();
    let camera = CameraSpec::new(64, 64, 90.0).unwrap();
    let sizes = MapSizes::for_spacing(0.5).unwrap();
    let mut maps = AgentMaps::new(sizes, EgoProjector::new(&camera, SENSOR_HEIGHT_M).unwrap());
    let o = sizes.origin();
    let mut heading = Heading::new(0).unwrap();
    for turns in 0..4u8 {
        maps.set_pose(0, 0, turns);
        maps.observe(&depth(&scene, 1.45, 1.45, heading, &camera), 0.0).unwrap();
        heading = heading.turn_right();
    }
    let (top, bottom, left, right) = (o - 15, o + 16, o - 15, o + 16);
    let g = &maps.geometric;
    let n = g.size() as i32;
    let mut obstacles = 0;
    for row in 0..n {
        for col in 0..n {
            // AV-WaN bins a point d ahead into cell ⌈10 d⌉ but a point x to the side into ⌊10 x⌋:
            // a wall seen from the side lands one cell inside the line it makes seen head-on.
            let band = |k: i32, lo: i32, hi: i32| k == lo || k == lo + 1 || k == hi - 1 || k == hi;
            let on_wall = (band(row, top, bottom) && (left..=right).contains(&col))
                || (band(col, left, right) && (top..=bottom).contains(&row));
            let inside = (top..=bottom).contains(&row) && (left..=right).contains(&col);
            if g.is_obstacle(row, col) {
                obstacles += 1;
                assert!(on_wall, "obstacle at ({row}, {col}) off the walls");
            }
            assert!(inside || !g.is_explored(row, col), "explored ({row}, {col}) outside the room");
        }
    }
    // Every wall is seen along its middle (the corners fall between views).
    for k in o - 10..=o + 10 {
        // Head-on, every wall lies on its line.
        for (row, col) in [(top, k), (bottom, k), (k, left), (k, right)] {
            assert!(g.is_obstacle(row, col), "wall cell ({row}, {col}) missing");
        }
    }
    assert!(obstacles >= 4 * 21);
    // The floor from 1.25 m on is explored free space; the agent's own cell is never an obstacle.
    assert!(g.is_explored(o - 14, o) && !g.is_obstacle(o - 14, o));
    assert!(!g.is_obstacle(o, o));
}
