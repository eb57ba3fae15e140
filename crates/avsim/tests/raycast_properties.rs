//! Seeded property tests of `RayMesh` against parry3d's own ray cast, plus edge cases.

use avsim::geometry::{Bvh, Material, RayMesh, TriangleMesh, PACKET_RAYS};
use avsim::testing::box_apartment;
use avsim::Vec3;
use parry3d::query::{Ray, RayCast};
use rand::{RngExt, SeedableRng};
use rand_chacha::ChaCha8Rng;

fn random_unit(rng: &mut ChaCha8Rng) -> Vec3 {
    loop {
        let v = Vec3::new(rng.random_range(-1.0..1.0), rng.random_range(-1.0..1.0), rng.random_range(-1.0..1.0));
        let l = v.length();
        if l > 0.1 && l <= 1.0 {
            return v / l;
        }
    }
}

fn random_point(rng: &mut ChaCha8Rng, lo: f32, hi: f32) -> Vec3 {
    Vec3::new(rng.random_range(lo..hi), rng.random_range(lo..hi), rng.random_range(lo..hi))
}

/// A soup of random triangles plus a few random boxes, inside [0, 4]³.
fn random_mesh(rng: &mut ChaCha8Rng, triangles: usize, boxes: usize) -> TriangleMesh {
    let mut mesh = TriangleMesh::default();
    let m = mesh.add_material(Material::from_color("grey", [0.5; 3]));
    for _ in 0..triangles {
        let a = random_point(rng, 0.0, 4.0);
        let size = rng.random_range(0.05..1.0);
        let b = a + random_unit(rng) * size;
        let c = a + random_unit(rng) * size;
        mesh.push_triangle(a, b, c, m);
    }
    for _ in 0..boxes {
        let min = random_point(rng, 0.0, 3.5);
        let max = min + random_point(rng, 0.05, 1.0);
        mesh.push_box(min, max, m);
    }
    mesh
}

fn parry_cast(rays: &RayMesh, origin: Vec3, dir: Vec3, max: f32) -> Option<f32> {
    rays.trimesh().cast_local_ray(&Ray::new(origin, dir), max, false)
}

#[test]
fn random_rays_agree_with_parry_on_random_meshes() {
    let mut rng = ChaCha8Rng::seed_from_u64(7);
    for (mesh_index, (tris, boxes)) in [(50, 0), (400, 5), (2000, 40), (5, 200)].into_iter().enumerate() {
        let mesh = random_mesh(&mut rng, tris, boxes);
        let rays = RayMesh::new(&mesh).unwrap();
        let mut hits = 0;
        for i in 0..1000 {
            let origin = random_point(&mut rng, -1.0, 5.0);
            let dir = random_unit(&mut rng);
            let max = if i % 4 == 0 { rng.random_range(0.1..3.0) } else { 100.0 };
            let ours = rays.cast(origin, dir, max);
            let theirs = parry_cast(&rays, origin, dir, max);
            match (ours, theirs) {
                (Some(h), Some(t)) => {
                    hits += 1;
                    assert!((h.distance - t).abs() < 1e-4, "mesh {mesh_index} ray {i}: {} vs parry {t}", h.distance);
                    let n = mesh.triangle_normal(h.triangle as usize);
                    assert!((n.dot(h.normal).abs() - 1.0).abs() < 1e-4, "normal is the hit triangle's");
                    assert!(h.normal.dot(dir) <= 0.0, "normal faces the ray origin");
                    let p = origin + dir * h.distance;
                    let [a, b, c] = mesh.triangles[h.triangle as usize].map(|v| mesh.positions[v as usize]);
                    assert!((p - a).dot(n).abs() < 1e-4, "hit point lies on the triangle's plane");
                    let _ = (b, c);
                }
                (None, None) => {}
                (ours, theirs) => {
                    panic!("mesh {mesh_index} ray {i} ({origin:?} {dir:?}): ours {ours:?} parry {theirs:?}")
                }
            }
            // The any-hit query agrees with the closest-hit query.
            let end = origin + dir * max.min(50.0);
            let expect = rays.cast(origin + dir * 1e-3, dir, max.min(50.0) - 2e-3).is_some();
            assert_eq!(rays.occluded(origin, end, 1e-3), expect, "mesh {mesh_index} ray {i}: occluded");
        }
        assert!(hits > 30, "mesh {mesh_index}: the test exercises hits ({hits})");
    }
}

fn quad_wall() -> (TriangleMesh, RayMesh) {
    // A 2 m × 2 m quad in the plane z = 0, two triangles sharing the diagonal (0,0)–(2,2).
    let mut mesh = TriangleMesh::default();
    let m = mesh.add_material(Material::from_color("grey", [0.5; 3]));
    let v = Vec3::new;
    mesh.push_quad(v(0.0, 0.0, 0.0), v(2.0, 0.0, 0.0), v(2.0, 2.0, 0.0), v(0.0, 2.0, 0.0), m);
    let rays = RayMesh::new(&mesh).unwrap();
    (mesh, rays)
}

#[test]
fn rays_through_a_shared_edge_do_not_slip_through() {
    let (_, rays) = quad_wall();
    for i in 0..=100 {
        let s = 2.0 * i as f32 / 100.0;
        let hit = rays.cast(Vec3::new(s, s, 3.0), Vec3::NEG_Z, 10.0);
        let hit = hit.unwrap_or_else(|| panic!("diagonal point {s} slipped through"));
        assert!((hit.distance - 3.0).abs() < 1e-6);
    }
}

#[test]
fn ray_along_an_edge_in_the_plane_does_not_hit() {
    let (_, rays) = quad_wall();
    // Grazing rays lying in the triangle's plane are parallel to it: no hit, no NaN.
    assert!(rays.cast(Vec3::new(-1.0, 0.0, 0.0), Vec3::X, 10.0).is_none());
    assert!(rays.cast(Vec3::new(-1.0, -1.0, 0.0), Vec3::new(1.0, 1.0, 0.0).normalize(), 10.0).is_none());
}

#[test]
fn origin_on_a_surface_reports_it_at_zero_and_offset_origins_escape() {
    let scene = avsim::scene::Scene::shoebox([4.0, 3.0, 5.0], &[0.2]).unwrap();
    let on_floor = Vec3::new(1.0, 0.0, 1.0);
    let hit = scene.rays.cast(on_floor, Vec3::Y, 100.0).unwrap();
    assert!(hit.distance < 1e-5, "the floor itself, at distance {}", hit.distance);
    let hit = scene.rays.cast(on_floor + Vec3::Y * 1e-4, Vec3::Y, 100.0).unwrap();
    assert!((hit.distance - (3.0 - 1e-4)).abs() < 1e-5, "the ceiling: {}", hit.distance);
}

#[test]
fn max_distance_cuts_off_and_is_inclusive() {
    let (_, rays) = quad_wall();
    let o = Vec3::new(0.5, 1.5, 3.0);
    assert!(rays.cast(o, Vec3::NEG_Z, 2.999).is_none());
    assert!(rays.cast(o, Vec3::NEG_Z, 3.0).is_some());
    assert!(rays.cast(o, Vec3::NEG_Z, 0.0).is_none());
    assert!(rays.cast(o, Vec3::Z, 100.0).is_none(), "the wall is behind");
    assert!(!rays.occluded(o, o + Vec3::NEG_Z * 2.9, 1e-3));
    assert!(rays.occluded(o, o + Vec3::NEG_Z * 3.1, 1e-3));
    assert!(!rays.occluded(o, o + Vec3::NEG_Z * 3.0005, 1e-3), "end point on the wall is excluded by epsilon");
}

#[test]
fn degenerate_triangles_are_never_hit_and_do_not_break_the_build() {
    let mut mesh = TriangleMesh::default();
    let m = mesh.add_material(Material::from_color("grey", [0.5; 3]));
    let v = Vec3::new;
    // Zero-area triangles: a point and a segment, both on the ray's path.
    mesh.push_triangle(v(0.0, 0.0, 1.0), v(0.0, 0.0, 1.0), v(0.0, 0.0, 1.0), m);
    mesh.push_triangle(v(-1.0, 0.0, 2.0), v(1.0, 0.0, 2.0), v(0.0, 0.0, 2.0), m);
    // Many identical triangles (coincident centroids) plus one real one behind them.
    for _ in 0..100 {
        mesh.push_triangle(v(5.0, 5.0, 5.0), v(5.0, 5.0, 5.0), v(5.0, 5.0, 5.0), m);
    }
    mesh.push_triangle(v(-1.0, -1.0, 3.0), v(1.0, -1.0, 3.0), v(0.0, 1.0, 3.0), m);
    let rays = RayMesh::new(&mesh).unwrap();
    let hit = rays.cast(Vec3::ZERO, Vec3::Z, 10.0).unwrap();
    assert_eq!(hit.triangle, 102);
    assert!((hit.distance - 3.0).abs() < 1e-6);
    assert!(rays.cast(Vec3::new(5.0, 5.0, 0.0), Vec3::Z, 10.0).is_none());
}

#[test]
fn barycentrics_interpolate_the_hit_point() {
    let (mesh, rays) = quad_wall();
    let o = Vec3::new(1.5, 0.3, 2.0);
    let h = rays.cast_uv(o, Vec3::NEG_Z, 10.0).unwrap();
    let [a, b, c] = mesh.triangles[h.hit.triangle as usize].map(|v| mesh.positions[v as usize]);
    let [w0, w1, w2] = h.barycentric;
    let p = a * w0 + b * w1 + c * w2;
    assert!((p - Vec3::new(1.5, 0.3, 0.0)).length() < 1e-5, "{p:?}");
}

#[test]
fn batch_cast_matches_single_rays_for_any_thread_count() {
    let mut rng = ChaCha8Rng::seed_from_u64(3);
    let mesh = random_mesh(&mut rng, 300, 10);
    let rays = RayMesh::new(&mesh).unwrap();
    let origins: Vec<[f32; 3]> = (0..5000).map(|_| random_point(&mut rng, -1.0, 5.0).to_array()).collect();
    let dirs: Vec<[f32; 3]> = (0..5000).map(|_| random_unit(&mut rng).to_array()).collect();
    let mut one = vec![0.0; 5000];
    let mut two = vec![0.0; 5000];
    rays.cast_distances(&origins, &dirs, 100.0, 1, &mut one).unwrap();
    rays.cast_distances(&origins, &dirs, 100.0, 2, &mut two).unwrap();
    assert_eq!(one, two);
    let expect = rays.cast(Vec3::from_array(origins[17]), Vec3::from_array(dirs[17]), 100.0);
    assert_eq!(expect.map_or(f32::INFINITY, |h| h.distance), one[17]);
    assert!(rays.cast_distances(&origins, &dirs[..10], 100.0, 1, &mut one).is_err());
    assert!(rays.cast_distances(&origins, &dirs, 100.0, 0, &mut one).is_err());
}

#[test]
fn an_empty_hierarchy_hits_nothing() {
    let bvh = avsim::geometry::Bvh::build(&[], &[]);
    assert!(bvh.closest(Vec3::ZERO, Vec3::X, 10.0).is_none());
    assert!(!bvh.any_hit(Vec3::ZERO, Vec3::X, 10.0));
}

/// A packet of rays around `axis` from `origin`: a cone of half-width `spread` (radians-ish),
/// with some lanes switched off (`t_max` 0 or NaN, a NaN direction) and some cut short.
fn random_packet(rng: &mut ChaCha8Rng, axis: Vec3, spread: f32) -> ([Vec3; PACKET_RAYS], [f32; PACKET_RAYS]) {
    let mut dirs = [Vec3::ZERO; PACKET_RAYS];
    let mut t_max = [100.0f32; PACKET_RAYS];
    for r in 0..PACKET_RAYS {
        dirs[r] = (axis + random_unit(rng) * spread).normalize();
        match rng.random_range(0..16) {
            0 => t_max[r] = 0.0,
            1 => t_max[r] = f32::NAN,
            2 => dirs[r] = Vec3::new(f32::NAN, 0.0, 1.0),
            3 | 4 => t_max[r] = rng.random_range(0.1..3.0),
            _ => {}
        }
    }
    (dirs, t_max)
}

#[test]
fn packets_give_every_ray_its_single_ray_hit() {
    let mut rng = ChaCha8Rng::seed_from_u64(11);
    let mut apartment = box_apartment(3, 7);
    let mut duplicated = random_mesh(&mut rng, 300, 10);
    // Every triangle twice: exact ties, which both paths must break the same way.
    duplicated.append(&duplicated.clone());
    apartment.append(&random_mesh(&mut rng, 50, 0));
    for mesh in [random_mesh(&mut rng, 2000, 40), duplicated, apartment] {
        let bvh = Bvh::build(&mesh.positions, &mesh.triangles);
        let (mut hits, mut lanes) = (0, 0);
        for i in 0..400 {
            let origin = random_point(&mut rng, -1.0, 5.0);
            // Coherent (camera-like) packets, wide ones, and one of every direction.
            let spread = [0.02, 0.3, 3.0][i % 3];
            let axis = random_unit(&mut rng);
            let (dirs, t_max) = random_packet(&mut rng, axis, spread);
            let packet = bvh.closest_packet(origin, &dirs, &t_max);
            for r in 0..PACKET_RAYS {
                assert_eq!(packet[r], bvh.closest(origin, dirs[r], t_max[r]), "packet {i}, lane {r}");
                hits += packet[r].is_some() as usize;
                lanes += 1;
            }
        }
        assert!(hits > lanes / 10, "{hits} hits of {lanes}: the packets must exercise hits");
    }
    let bvh = Bvh::build(&[], &[]);
    assert_eq!(bvh.closest_packet(Vec3::ZERO, &[Vec3::X; PACKET_RAYS], &[1.0; PACKET_RAYS]), [None; PACKET_RAYS]);
}

#[test]
fn ties_go_to_the_same_triangle_whichever_way_the_ray_enters() {
    // Two identical walls: a ray from either side, alone or in a packet, reports the wall that
    // comes last in the mesh.
    let (mut mesh, _) = quad_wall();
    mesh.append(&mesh.clone());
    let rays = RayMesh::new(&mesh).unwrap();
    let front = rays.cast(Vec3::new(1.2, 0.4, 3.0), Vec3::NEG_Z, 10.0).unwrap();
    let dirs = [Vec3::NEG_Z; PACKET_RAYS];
    let packet = rays.cast_uv_packet(Vec3::new(1.2, 0.4, 3.0), &dirs, PACKET_RAYS, 10.0);
    assert!(packet.iter().all(|h| h.map(|h| h.hit) == Some(front)));
    let back = rays.cast(Vec3::new(1.2, 0.4, -3.0), Vec3::Z, 10.0).unwrap();
    assert_eq!(back.triangle, front.triangle);
    let a = front.triangle as usize;
    assert!(a >= mesh.triangles.len() / 2, "triangle {a}: the later copy wins");
    let twin = a - mesh.triangles.len() / 2;
    let corners = |t: usize| mesh.triangles[t].map(|v| mesh.positions[v as usize]);
    assert_eq!(corners(a), corners(twin), "the wall and its twin coincide");
}

#[test]
fn batch_cast_of_camera_rays_matches_single_rays() {
    // Runs of rays from one origin go as packets inside `cast_distances`.
    let mesh = box_apartment(0, 7);
    let rays = RayMesh::new(&mesh).unwrap();
    let (mut origins, mut dirs) = (Vec::new(), Vec::new());
    for y in 0..40 {
        for x in 0..37 {
            origins.push([3.0, 1.25, 4.0]);
            dirs.push(Vec3::new(x as f32 / 37.0 - 0.5, 0.5 - y as f32 / 40.0, -1.0).normalize().to_array());
        }
    }
    let mut out = vec![0.0; dirs.len()];
    rays.cast_distances(&origins, &dirs, 100.0, 1, &mut out).unwrap();
    for ((o, d), t) in origins.iter().zip(&dirs).zip(&out) {
        let single = rays.cast(Vec3::from_array(*o), Vec3::from_array(*d), 100.0);
        assert_eq!(single.map_or(f32::INFINITY, |h| h.distance), *t);
    }
    assert!(out.iter().all(|t| t.is_finite()), "a closed apartment: every ray hits");
}
