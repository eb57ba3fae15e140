//! Sampling the graph from a scene: floor probes by downward rays (through the scene's
//! [`RayMesh`](crate::geometry::RayMesh)), body clearance and edge sweeps by parry shape queries
//! against the scene mesh.

use super::config::NavConfig;
use super::graph::{NavGraph, NO_NEIGHBOR};
use crate::error::{Error, Result};
use crate::math::Vec3;
use crate::scene::Scene;
use parry3d::math::Pose;
use parry3d::query::{self, ShapeCastOptions};
use parry3d::shape::Capsule;
use rayon::prelude::*;

/// Most floor levels kept per lattice column (storeys, furniture tops).
const MAX_LEVELS: usize = 4;
/// Most surfaces a downward probe passes through.
const MAX_PROBE_HITS: usize = 24;
/// A floor's normal must be within ~37° of vertical.
const MIN_FLOOR_NORMAL_Y: f32 = 0.8;
/// Most lattice points considered before refusing (memory guard).
const MAX_LATTICE_POINTS: usize = 50_000_000;

/// The agent's body and the queries made with it.
struct Body<'a> {
    scene: &'a Scene,
    capsule: Capsule,
    /// Height of the capsule centre above the floor, metres.
    center_y: f32,
    config: NavConfig,
}

impl Body<'_> {
    fn new(scene: &Scene, config: NavConfig) -> Body<'_> {
        // The capsule spans [floor + max_step, floor + height].
        let radius = config.agent_radius_m;
        let half = 0.5 * (config.agent_height_m - config.max_step_m) - radius;
        let center_y = config.max_step_m + radius + half;
        Body { scene, capsule: Capsule::new_y(half.max(0.0), radius), center_y, config }
    }

    /// Whether the body standing on `floor` touches nothing.
    fn fits(&self, floor: Vec3) -> bool {
        let pose = Pose::from_translation(floor + Vec3::Y * self.center_y);
        let hit = query::intersection_test(&pose, &self.capsule, &Pose::IDENTITY, self.scene.rays.trimesh());
        matches!(hit, Ok(r) if !r.intersecting)
    }

    /// Whether the body can walk from floor point `a` to floor point `b`: a swept capsule, rays
    /// at knee and chest height, and floor under the midpoint.
    fn can_walk(&self, a: Vec3, b: Vec3) -> bool {
        let rays = &self.scene.rays;
        let cfg = &self.config;
        for h in [cfg.max_step_m + 0.05, 0.5 * cfg.agent_height_m, cfg.agent_height_m - 0.05] {
            if rays.occluded(a + Vec3::Y * h, b + Vec3::Y * h, 1e-4) {
                return false;
            }
        }
        let mid = 0.5 * (a + b);
        let top = a.y.max(b.y) + cfg.max_step_m + 0.05;
        let below = match rays.cast(Vec3::new(mid.x, top, mid.z), Vec3::NEG_Y, 2.0 * cfg.max_step_m + 0.1) {
            Some(hit) => top - hit.distance,
            None => return false,
        };
        if below < a.y.min(b.y) - cfg.max_step_m {
            return false;
        }
        let pose = Pose::from_translation(a + Vec3::Y * self.center_y);
        let options = ShapeCastOptions { max_time_of_impact: 1.0, ..ShapeCastOptions::default() };
        let cast =
            query::cast_shapes(&pose, b - a, &self.capsule, &Pose::IDENTITY, Vec3::ZERO, rays.trimesh(), options);
        matches!(cast, Ok(None))
    }
}

/// Floor heights (y, metres, ascending) under the column at `(x, z)`: surfaces that face up,
/// have open space above them (the surface passed just before faces down, or there is none) and at
/// least `clearance_m` of it.
///
/// With `oriented == false` (meshes whose winding is unreliable) any horizontal surface with
/// another surface above it (a ceiling; the roof of a closed mesh is not a floor) is a candidate,
/// whatever either faces.
fn floor_levels(scene: &Scene, x: f32, z: f32, clearance_m: f32, oriented: bool) -> Vec<f32> {
    let top = scene.bounds.max.y + 0.05;
    let bottom = scene.bounds.min.y - 0.05;
    let mut levels = Vec::new();
    let mut y = top;
    // Height of the surface above and whether the space under it is open.
    let mut above: Option<(f32, bool)> = None;
    for _ in 0..MAX_PROBE_HITS {
        // The triangle's own (unflipped) normal is needed: `RayHit::normal` faces the origin.
        let Some(hit) = scene.rays.cast(Vec3::new(x, y, z), Vec3::NEG_Y, y - bottom) else { break };
        let hit_y = y - hit.distance;
        let Some(triangle) = scene.mesh.triangles.get(hit.triangle as usize) else { break };
        let [a, b, c] = triangle.map(|i| scene.mesh.positions.get(i as usize).copied().unwrap_or(Vec3::ZERO));
        let mut normal_y = (b - a).cross(c - a).normalize_or_zero().y;
        if !oriented {
            normal_y = normal_y.abs();
        }
        let open_above = if oriented { above.is_none_or(|(_, open)| open) } else { above.is_some() };
        let room = above.map_or(f32::INFINITY, |(ay, _)| ay - hit_y);
        if normal_y >= MIN_FLOOR_NORMAL_Y && open_above && room >= clearance_m {
            levels.push(hit_y);
        }
        above = Some((hit_y, normal_y < 0.0));
        y = hit_y - 1e-4;
    }
    levels.reverse();
    levels.truncate(MAX_LEVELS);
    levels
}

impl NavGraph {
    /// Samples the navigation graph of `scene` (`docs/ARCHITECTURE.md`, "The task"): lattice points at multiples of
    /// `config.spacing_m` in x and z, floors found by downward rays, nodes where the agent's
    /// capsule (radius `agent_radius_m`, from `max_step_m` to `agent_height_m` above the floor)
    /// touches nothing, and edges between 4-neighbours whose floors differ by at most
    /// `max_step_m` and where the swept body meets nothing. Keeps the largest connected component
    /// (and those of at least `min_component_nodes` nodes when set).
    ///
    /// Errors: an invalid config ([`NavConfig::validate`]), a lattice too large for the spacing,
    /// or [`Error::NoWalkableFloor`].
    pub fn build(scene: &Scene, config: &NavConfig) -> Result<NavGraph> {
        config.validate()?;
        let s = config.spacing_m;
        let b = scene.bounds;
        let i0 = (b.min.x / s).ceil() as i64;
        let i1 = (b.max.x / s).floor() as i64;
        let j0 = (b.min.z / s).ceil() as i64;
        let j1 = (b.max.z / s).floor() as i64;
        let ni = (i1 - i0 + 1).max(0) as usize;
        let nj = (j1 - j0 + 1).max(0) as usize;
        if ni.saturating_mul(nj) > MAX_LATTICE_POINTS {
            return Err(Error::invalid(
                "spacing",
                s,
                format!("a {ni}×{nj} lattice over the scene is too large; use a larger spacing"),
            ));
        }
        let body = Body::new(scene, *config);

        // Floors and body clearance per column, in (j, i) order. Meshes with consistent winding
        // (floors face up) are probed with the oriented rule; if that finds no floor at all, the
        // winding is taken to be unreliable and any horizontal surface may be a floor.
        let probe = |oriented: bool| -> Vec<Vec<f32>> {
            (0..ni * nj)
                .into_par_iter()
                .map(|c| {
                    let (x, z) = (((c % ni) as i64 + i0) as f32 * s, ((c / ni) as i64 + j0) as f32 * s);
                    let mut levels = floor_levels(scene, x, z, config.agent_height_m, oriented);
                    levels.retain(|&y| body.fits(Vec3::new(x, y, z)));
                    levels
                })
                .collect()
        };
        let mut columns = probe(true);
        if columns.iter().all(Vec::is_empty) {
            columns = probe(false);
        }
        let mut column_start = Vec::with_capacity(ni * nj + 1);
        let mut positions = Vec::new();
        let mut grid = Vec::new();
        for (c, levels) in columns.iter().enumerate() {
            column_start.push(positions.len() as u32);
            let (gi, gj) = ((c % ni) as i64 + i0, (c / ni) as i64 + j0);
            for &y in levels {
                positions.push(Vec3::new(gi as f32 * s, y, gj as f32 * s));
                grid.push([gi as i32, gj as i32]);
            }
        }
        column_start.push(positions.len() as u32);
        if positions.is_empty() {
            return Err(Error::NoWalkableFloor(format!(
                "no point of the {ni}×{nj} lattice (spacing {s} m) over the scene bounds {:?}–{:?} has an \
                 upward-facing floor with {} m of free space above where a body of radius {} m fits",
                b.min, b.max, config.agent_height_m, config.agent_radius_m
            )));
        }

        // Edges towards +z (heading 2) and +x (heading 3), each checked once.
        let column_of = |gi: i32, gj: i32| -> Option<usize> {
            let (ci, cj) = (gi as i64 - i0, gj as i64 - j0);
            (ci >= 0 && cj >= 0 && (ci as usize) < ni && (cj as usize) < nj).then(|| cj as usize * ni + ci as usize)
        };
        let forward: Vec<[u32; 2]> = (0..positions.len())
            .into_par_iter()
            .map(|n| {
                let p = positions[n];
                let [gi, gj] = grid[n];
                let mut out = [NO_NEIGHBOR; 2];
                for (k, (di, dj)) in [(0, 1), (1, 0)].into_iter().enumerate() {
                    let Some(c) = column_of(gi + di, gj + dj) else { continue };
                    let range = column_start[c] as usize..column_start[c + 1] as usize;
                    let best = range
                        .filter(|&m| (positions[m].y - p.y).abs() <= config.max_step_m)
                        .min_by(|&a, &b| (positions[a].y - p.y).abs().total_cmp(&(positions[b].y - p.y).abs()));
                    if let Some(m) = best {
                        if body.can_walk(p, positions[m]) {
                            out[k] = m as u32;
                        }
                    }
                }
                out
            })
            .collect();
        let mut neighbors = vec![[NO_NEIGHBOR; 4]; positions.len()];
        for (n, [pz, px]) in forward.into_iter().enumerate() {
            if pz != NO_NEIGHBOR {
                neighbors[n][2] = pz;
                neighbors[pz as usize][0] = n as u32;
            }
            if px != NO_NEIGHBOR {
                neighbors[n][3] = px;
                neighbors[px as usize][1] = n as u32;
            }
        }
        let full = NavGraph { positions, neighbors, grid, spacing_m: s };
        Ok(full.keep_components(config.min_component_nodes))
    }

    /// The subgraph of the largest connected component (lowest node on ties), plus every component
    /// of at least `min_nodes` nodes when given. Node order is preserved.
    fn keep_components(self, min_nodes: Option<usize>) -> NavGraph {
        let n = self.positions.len();
        let mut label = vec![u32::MAX; n];
        let mut sizes: Vec<usize> = Vec::new();
        let mut stack = Vec::new();
        for start in 0..n {
            if label[start] != u32::MAX {
                continue;
            }
            let id = sizes.len() as u32;
            label[start] = id;
            stack.push(start);
            let mut size = 0;
            while let Some(v) = stack.pop() {
                size += 1;
                for &m in &self.neighbors[v] {
                    if m != NO_NEIGHBOR && label[m as usize] == u32::MAX {
                        label[m as usize] = id;
                        stack.push(m as usize);
                    }
                }
            }
            sizes.push(size);
        }
        let largest = sizes.iter().enumerate().max_by(|a, b| a.1.cmp(b.1).then(b.0.cmp(&a.0))).map_or(0, |(i, _)| i);
        let keep: Vec<bool> =
            sizes.iter().enumerate().map(|(i, &sz)| i == largest || min_nodes.is_some_and(|k| sz >= k)).collect();
        let mut remap = vec![NO_NEIGHBOR; n];
        let mut next = 0u32;
        for v in 0..n {
            if keep[label[v] as usize] {
                remap[v] = next;
                next += 1;
            }
        }
        let mut out = NavGraph {
            positions: Vec::with_capacity(next as usize),
            neighbors: Vec::with_capacity(next as usize),
            grid: Vec::with_capacity(next as usize),
            spacing_m: self.spacing_m,
        };
        for v in 0..n {
            if remap[v] != NO_NEIGHBOR {
                out.positions.push(self.positions[v]);
                out.grid.push(self.grid[v]);
                out.neighbors.push(self.neighbors[v].map(|m| if m == NO_NEIGHBOR { m } else { remap[m as usize] }));
            }
        }
        out
    }
}
