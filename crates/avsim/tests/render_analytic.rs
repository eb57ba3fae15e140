//! The renderer against analytic depth: walls, floor rows, yaw convention, image orientation,
//! and distinct colours per material.

use avsim::geometry::{MaterialKind, TriangleMesh};
use avsim::render::{render, render_into, CameraSpec, Sensors};
use avsim::scene::{Scene, SceneSource};
use avsim::Vec3;

/// Camera-frame vertical tangent of the centre of `row` (positive above the horizon).
fn row_tan(camera: &CameraSpec, row: u32) -> f32 {
    let tan_x = (camera.hfov_deg().to_radians() / 2.0).tan();
    let tan_y = tan_x * camera.height() as f32 / camera.width() as f32;
    (1.0 - 2.0 * (row as f32 + 0.5) / camera.height() as f32) * tan_y
}

#[test]
fn facing_a_wall_every_pixel_has_the_wall_distance_as_z_depth() {
    let scene = Scene::shoebox([4.0, 3.0, 5.0], &[0.2]).unwrap();
    // 60° × ~34°: every ray meets the z = 0 wall, 3 m ahead, before any other surface.
    let camera = CameraSpec::new(64, 32, 60.0).unwrap();
    let frame = render(&scene, Vec3::new(2.0, 1.25, 3.0), 0.0, &camera, Sensors::DEPTH).unwrap();
    let depth = frame.depth.unwrap();
    assert_eq!(depth.len(), 64 * 32);
    for (i, d) in depth.iter().enumerate() {
        assert!((d - 3.0).abs() < 1e-4, "pixel {i}: z-depth {d}, expected 3 (not the ray length)");
    }
}

#[test]
fn floor_rows_have_analytic_depth() {
    let scene = Scene::shoebox([20.0, 3.0, 20.0], &[0.2]).unwrap();
    let camera = CameraSpec::new(48, 48, 60.0).unwrap();
    let h = 1.25;
    let depth = render(&scene, Vec3::new(10.0, h, 18.0), 0.0, &camera, Sensors::DEPTH).unwrap().depth.unwrap();
    let mut checked = 0;
    for row in 0..camera.height() {
        let tan_below = -row_tan(&camera, row);
        if tan_below < 0.1 {
            continue; // at or above the horizon, or far enough to reach the far wall
        }
        let expected = h / tan_below;
        for col in 0..camera.width() {
            let d = depth[(row * camera.width() + col) as usize];
            assert!((d - expected).abs() < 1e-4 * expected.max(1.0), "row {row} col {col}: {d} vs {expected}");
            checked += 1;
        }
    }
    assert!(checked >= 48 * 20, "{checked}");
}

#[test]
fn yaw_zero_sees_minus_z_and_yaw_ninety_sees_minus_x() {
    let scene = Scene::shoebox([4.0, 3.0, 6.0], &[0.2]).unwrap();
    let camera = CameraSpec::new(2, 2, 10.0).unwrap(); // four near-axis pixels
    let eye = Vec3::new(1.0, 1.25, 2.0);
    for (yaw, expected) in [(0.0, 2.0), (90.0, 1.0), (180.0, 4.0), (270.0, 3.0), (-90.0, 3.0), (450.0, 1.0)] {
        let depth = render(&scene, eye, yaw, &camera, Sensors::DEPTH).unwrap().depth.unwrap();
        for d in depth {
            assert!((d - expected).abs() < 1e-4, "yaw {yaw}: {d} vs {expected}");
        }
    }
}

#[test]
fn top_rows_see_the_ceiling_and_bottom_rows_the_floor() {
    let scene = Scene::shoebox([20.0, 3.0, 20.0], &[0.2]).unwrap();
    let camera = CameraSpec::new(32, 32, 90.0).unwrap();
    let eye = Vec3::new(10.0, 1.25, 10.0);
    let depth = render(&scene, eye, 0.0, &camera, Sensors::DEPTH).unwrap().depth.unwrap();
    let (top, bottom) = (depth[16], depth[31 * 32 + 16]);
    let ceiling = (3.0 - 1.25) / row_tan(&camera, 0);
    let floor = 1.25 / -row_tan(&camera, 31);
    assert!((top - ceiling).abs() < 1e-4, "top {top} vs ceiling {ceiling}");
    assert!((bottom - floor).abs() < 1e-4, "bottom {bottom} vs floor {floor}");
}

/// A 6 m × 6 m room: wood floor, painted gypsum walls, plaster ceiling (walls as thin boxes).
fn two_material_room() -> Scene {
    let mut mesh = TriangleMesh::default();
    let floor = mesh.add_material(MaterialKind::WoodFloor.material());
    let wall = mesh.add_material(MaterialKind::PaintedGypsum.material());
    let ceiling = mesh.add_material(MaterialKind::Plaster.material());
    let v = Vec3::new;
    mesh.push_box(v(0.0, -0.1, 0.0), v(6.0, 0.0, 6.0), floor);
    mesh.push_box(v(0.0, 2.5, 0.0), v(6.0, 2.6, 6.0), ceiling);
    mesh.push_box(v(0.0, 0.0, -0.1), v(6.0, 2.5, 0.0), wall);
    mesh.push_box(v(0.0, 0.0, 6.0), v(6.0, 2.5, 6.1), wall);
    mesh.push_box(v(-0.1, 0.0, 0.0), v(0.0, 2.5, 6.0), wall);
    mesh.push_box(v(6.0, 0.0, 0.0), v(6.1, 2.5, 6.0), wall);
    Scene::from_mesh(mesh, SceneSource::Mesh, vec![]).unwrap()
}

fn mean_rgb(rgb: &[u8], width: u32, rows: std::ops::Range<u32>) -> [f32; 3] {
    let mut sum = [0.0f32; 3];
    let mut n = 0.0;
    for row in rows {
        for col in 0..width {
            let i = 3 * (row * width + col) as usize;
            for k in 0..3 {
                sum[k] += rgb[i + k] as f32;
            }
            n += 1.0;
        }
    }
    sum.map(|s| s / n)
}

#[test]
fn floor_and_wall_materials_give_different_colours() {
    let scene = two_material_room();
    let camera = CameraSpec::new(64, 64, 90.0).unwrap();
    let frame = render(&scene, Vec3::new(3.0, 1.25, 5.0), 0.0, &camera, Sensors::BOTH).unwrap();
    let rgb = frame.rgb.unwrap();
    assert_eq!(rgb.len(), 64 * 64 * 3);
    let wall = mean_rgb(&rgb, 64, 28..36); // around the horizon: the far wall, 5 m ahead
    let floor = mean_rgb(&rgb, 64, 56..64);
    // Wood floor is brown (red > blue), the gypsum wall blue-grey (blue ≥ red).
    assert!(floor[0] > floor[2] + 20.0, "floor {floor:?}");
    assert!(wall[2] >= wall[0], "wall {wall:?}");
    let diff: f32 = (0..3).map(|k| (wall[k] - floor[k]).abs()).sum();
    assert!(diff > 40.0, "wall {wall:?} floor {floor:?}");
    // The planks pattern varies across the floor.
    let floor_px: Vec<&[u8]> = rgb[56 * 64 * 3..].chunks(3).collect();
    assert!(floor_px.iter().any(|p| p != &floor_px[0]));
}

#[test]
fn nothing_hit_gives_zero_depth_and_black() {
    let scene = two_material_room();
    let camera = CameraSpec::new(8, 8, 60.0).unwrap();
    // Outside the room, looking away from it (yaw 180 faces +z).
    let frame = render(&scene, Vec3::new(3.0, 1.0, 20.0), 180.0, &camera, Sensors::BOTH).unwrap();
    assert!(frame.depth.unwrap().iter().all(|&d| d == 0.0));
    assert!(frame.rgb.unwrap().iter().all(|&c| c == 0));
}

#[test]
fn bad_input_is_an_error() {
    let scene = two_material_room();
    let camera = CameraSpec::default();
    let mut short = vec![0.0; 10];
    let e = render_into(&scene, Vec3::ONE, 0.0, &camera, Some(&mut short), None).unwrap_err().to_string();
    assert!(e.contains("depth") && e.contains("16384"), "{e}");
    let e = render(&scene, Vec3::new(f32::NAN, 1.0, 1.0), 0.0, &camera, Sensors::DEPTH).unwrap_err().to_string();
    assert!(e.contains("position") && e.contains("NaN"), "{e}");
    assert!(render(&scene, Vec3::ONE, f32::INFINITY, &camera, Sensors::DEPTH).is_err());
}
