//! Test and benchmark support (feature `test-support`, not part of the simulator): a box-built
//! apartment, 12 m × 12 m, 2.7 m high, six rooms behind interior walls with 0.9 m door gaps, and
//! seeded furniture boxes (~40), all from [`TriangleMesh::push_box`]; the random-ray workload
//! of the ray benchmarks; the bodies of the fuzz targets ([`fuzz`]); the per-step audio of an
//! env from a given sound and RIR ([`audio`]); the acoustic benchmark's measurements
//! ([`acoustics`]). The binding's hidden `_native._testing` hooks call these.

use crate::geometry::{MaterialKind, TriangleMesh};
use crate::math::Vec3;
use rand::{RngExt, SeedableRng};
use rand_chacha::ChaCha8Rng;

pub mod acoustics;
pub mod audio;
pub mod fuzz;

/// Apartment edge length in metres.
pub const APARTMENT_SIZE_M: f32 = 12.0;
/// Ceiling height in metres.
pub const APARTMENT_HEIGHT_M: f32 = 2.7;

/// Builds the apartment with `furniture_per_room` boxes in each of its six rooms, placed by `seed`.
///
/// Floor top at y = 0 (wood), ceiling at y = 2.7 (acoustic tile), walls 0.1 m thick (painted
/// gypsum), furniture of wood or upholstery. Rooms are 4 m × 6 m: interior walls at x = 4, x = 8
/// and z = 6, each with a door gap per room.
pub fn box_apartment(seed: u64, furniture_per_room: usize) -> TriangleMesh {
    let mut mesh = TriangleMesh::default();
    let floor = mesh.add_material(MaterialKind::WoodFloor.material());
    let ceiling = mesh.add_material(MaterialKind::AcousticTile.material());
    let wall = mesh.add_material(MaterialKind::PaintedGypsum.material());
    let wood = mesh.add_material(MaterialKind::WoodFurniture.material());
    let fabric = mesh.add_material(MaterialKind::Upholstery.material());
    let (s, h, t) = (APARTMENT_SIZE_M, APARTMENT_HEIGHT_M, 0.1);
    let v = Vec3::new;
    mesh.push_box(v(-t, -t, -t), v(s + t, 0.0, s + t), floor);
    mesh.push_box(v(-t, h, -t), v(s + t, h + t, s + t), ceiling);
    // Outer walls.
    mesh.push_box(v(-t, 0.0, -t), v(s + t, h, 0.0), wall);
    mesh.push_box(v(-t, 0.0, s), v(s + t, h, s + t), wall);
    mesh.push_box(v(-t, 0.0, 0.0), v(0.0, h, s), wall);
    mesh.push_box(v(s, 0.0, 0.0), v(s + t, h, s), wall);
    // Interior walls along z at x = 4 and x = 8, a door gap in each room.
    let door = 0.9;
    for x in [4.0, 8.0] {
        for (z0, z1) in [(0.0, 2.0), (2.0 + door, 8.0), (8.0 + door, s)] {
            mesh.push_box(v(x - t / 2.0, 0.0, z0), v(x + t / 2.0, h, z1), wall);
        }
    }
    // Interior wall along x at z = 6, a door gap per room.
    for room in 0..3 {
        let x0 = room as f32 * 4.0;
        for (a, b) in [(0.0, 1.5), (1.5 + door, 4.0)] {
            mesh.push_box(v(x0 + a, 0.0, 6.0 - t / 2.0), v(x0 + b, h, 6.0 + t / 2.0), wall);
        }
    }
    let mut rng = ChaCha8Rng::seed_from_u64(seed);
    for room in 0..6 {
        let (x0, z0) = ((room % 3) as f32 * 4.0, (room / 3) as f32 * 6.0);
        for _ in 0..furniture_per_room {
            let size = v(rng.random_range(0.4..1.6), rng.random_range(0.4..1.2), rng.random_range(0.4..1.2));
            let x = rng.random_range(x0 + 0.3..x0 + 4.0 - 0.3 - size.x);
            let z = rng.random_range(z0 + 0.3..z0 + 6.0 - 0.3 - size.z);
            let material = if rng.random_range(0.0..1.0) < 0.5 { wood } else { fabric };
            mesh.push_box(v(x, 0.0, z), v(x + size.x, size.y, z + size.z), material);
        }
    }
    mesh
}

/// `n` seeded rays with origins uniform in `mesh`'s bounding box and uniform random unit
/// directions: the incoherent-ray workload of the ray benchmarks.
pub fn random_rays(mesh: &TriangleMesh, n: usize, seed: u64) -> (Vec<[f32; 3]>, Vec<[f32; 3]>) {
    let b = mesh.bounds();
    let mut rng = ChaCha8Rng::seed_from_u64(seed);
    let origins = (0..n)
        .map(|_| {
            [rng.random_range(b.min.x..b.max.x), rng.random_range(b.min.y..b.max.y), rng.random_range(b.min.z..b.max.z)]
        })
        .collect();
    let dirs = (0..n)
        .map(|_| {
            let v = Vec3::new(rng.random_range(-1.0..1.0), rng.random_range(-1.0..1.0), rng.random_range(-1.0..1.0));
            v.normalize_or(Vec3::Y).to_array()
        })
        .collect();
    (origins, dirs)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn apartment_is_valid_and_seeded() {
        let a = box_apartment(1, 7);
        a.validate().unwrap();
        assert_eq!(a.num_triangles(), (2 + 4 + 6 + 6 + 42) * 12);
        assert_eq!(a, box_apartment(1, 7));
        assert_ne!(a, box_apartment(2, 7));
        let b = a.bounds();
        assert!((b.max.x - 12.1).abs() < 1e-5 && (b.max.y - 2.8).abs() < 1e-5);
    }
}
