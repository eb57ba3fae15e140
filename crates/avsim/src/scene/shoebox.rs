//! Empty box rooms for validating acoustics against analytic formulas and other simulators.

use super::{Room, RoomKind, Scene, SceneSource};
use crate::error::{Error, Result};
use crate::geometry::{Material, TriangleMesh, NUM_BANDS};
use crate::math::Vec3;

/// Per-band absorption from one broadband value or one value per band.
pub fn absorption_bands(absorption: &[f32]) -> Result<[f32; NUM_BANDS]> {
    let bands = match absorption.len() {
        1 => [absorption[0]; NUM_BANDS],
        NUM_BANDS => {
            let mut b = [0.0; NUM_BANDS];
            b.copy_from_slice(absorption);
            b
        }
        n => {
            return Err(Error::invalid(
                "absorption",
                format!("{absorption:?}"),
                format!("expected 1 broadband value or {NUM_BANDS} per-band values, got {n}"),
            ))
        }
    };
    if let Some(a) = bands.iter().find(|a| !(0.0..=1.0).contains(*a)) {
        return Err(Error::invalid("absorption", a, "each coefficient must lie in [0, 1]"));
    }
    Ok(bands)
}

impl Scene {
    /// An empty room spanning `[0, x] × [0, y] × [0, z]` for `size = (x, y, z)` metres, `y` the
    /// height, every surface with the same absorption (one broadband value or one per octave band)
    /// and a small scattering coefficient (0.1).
    pub fn shoebox(size: [f32; 3], absorption: &[f32]) -> Result<Scene> {
        if let Some(s) = size.iter().find(|s| !(s.is_finite() && **s > 0.0 && **s <= 1000.0)) {
            return Err(Error::invalid("size", s, "room dimensions must be finite, positive metres (≤ 1000)"));
        }
        let bands = absorption_bands(absorption)?;
        let mut mesh = TriangleMesh::default();
        let material = mesh.add_material(Material::with_absorption("shoebox", bands, 0.1));
        let [x, y, z] = size;
        let v = Vec3::new;
        // Six inward-facing faces.
        mesh.push_quad(v(0.0, 0.0, 0.0), v(0.0, 0.0, z), v(x, 0.0, z), v(x, 0.0, 0.0), material); // floor, faces +y
        mesh.push_quad(v(0.0, y, 0.0), v(x, y, 0.0), v(x, y, z), v(0.0, y, z), material); // ceiling, faces −y
        mesh.push_quad(v(0.0, 0.0, 0.0), v(x, 0.0, 0.0), v(x, y, 0.0), v(0.0, y, 0.0), material); // z = 0, faces +z
        mesh.push_quad(v(0.0, 0.0, z), v(0.0, y, z), v(x, y, z), v(x, 0.0, z), material); // z = z, faces −z
        mesh.push_quad(v(0.0, 0.0, 0.0), v(0.0, y, 0.0), v(0.0, y, z), v(0.0, 0.0, z), material); // x = 0, faces +x
        mesh.push_quad(v(x, 0.0, 0.0), v(x, 0.0, z), v(x, y, z), v(x, y, 0.0), material); // x = x, faces −x
        let room =
            Room { kind: RoomKind::Empty, min_xz: [0.0, 0.0], max_xz: [x, z], floor_y: 0.0, ceiling_height_m: y };
        Scene::from_mesh(mesh, SceneSource::Shoebox, vec![room])
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn shoebox_rays_hit_walls_at_analytic_distances() {
        let scene = Scene::shoebox([4.0, 3.0, 5.0], &[0.2]).unwrap();
        assert_eq!(scene.num_triangles(), 12);
        let origin = Vec3::new(1.0, 1.5, 2.0);
        let cases = [
            (Vec3::X, 3.0),
            (Vec3::NEG_X, 1.0),
            (Vec3::Y, 1.5),
            (Vec3::NEG_Y, 1.5),
            (Vec3::Z, 3.0),
            (Vec3::NEG_Z, 2.0),
        ];
        for (dir, expected) in cases {
            let hit = scene.rays.cast(origin, dir, 100.0).expect("closed room");
            assert!((hit.distance - expected).abs() < 1e-5, "{dir:?}: {} vs {expected}", hit.distance);
            assert!(hit.normal.dot(dir) < -0.99, "normal faces the ray origin");
        }
    }

    #[test]
    fn bad_shoebox_arguments_are_named() {
        let e = Scene::shoebox([0.0, 3.0, 5.0], &[0.2]).err().unwrap().to_string();
        assert!(e.contains("size"), "{e}");
        let e = Scene::shoebox([4.0, 3.0, 5.0], &[1.5]).err().unwrap().to_string();
        assert!(e.contains("absorption") && e.contains("1.5"), "{e}");
        let e = Scene::shoebox([4.0, 3.0, 5.0], &[0.1, 0.2]).err().unwrap().to_string();
        assert!(e.contains("got 2"), "{e}");
    }
}
