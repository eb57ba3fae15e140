//! Writing a scene in SoundSpaces' layout: its mesh (z up, as Replica's are), `points.txt`,
//! `graph.pkl`, RIR files and sounds. What to write is chosen by the task layer
//! (`task::export`), which draws the episodes and renders the RIRs.

use super::pickle::{write_graph, PickledGraph};
use super::points::{write_points, Point};
use super::rirs::{write_rir, BinauralRir};
use super::{floor_to_mesh_point, Layout};
use crate::error::{Error, Result};
use crate::geometry::io::save_mesh;
use crate::geometry::TriangleMesh;
use crate::math::Vec3;
use crate::nav::{Heading, NavGraph};
use std::path::Path;

fn create_parent(path: &Path) -> Result<()> {
    match path.parent() {
        Some(dir) => std::fs::create_dir_all(dir).map_err(|e| Error::io(dir, e)),
        None => Ok(()),
    }
}

/// Writes `scene`'s mesh (turned z up: `(x, y, z) → (x, −z, y)`, the inverse of loading with
/// `UpAxis::Z`) and its graph: `points.txt` rows and `graph.pkl` nodes numbered by our node
/// index, nodes' `point` the floor point in the habitat frame, as SoundSpaces' files hold them.
pub fn write_scene(layout: &Layout, scene: &str, mesh: &TriangleMesh, nav: &NavGraph) -> Result<()> {
    let mesh_file = layout.mesh_file(scene);
    create_parent(&mesh_file)?;
    let mut z_up = mesh.clone();
    for p in &mut z_up.positions {
        *p = Vec3::new(p.x, -p.z, p.y);
    }
    save_mesh(&z_up, &mesh_file)?;
    let dir = layout.metadata_dir(scene);
    std::fs::create_dir_all(&dir).map_err(|e| Error::io(&dir, e))?;
    let points: Vec<Point> = nav
        .positions()
        .iter()
        .enumerate()
        .map(|(k, &p)| Point { index: k as i64, mesh: floor_to_mesh_point(layout.dataset, p) })
        .collect();
    write_points(&layout.points_file(scene), &points)?;
    let graph = PickledGraph {
        nodes: (0..nav.num_nodes() as i64).collect(),
        points: nav.positions().iter().map(|p| Some([p.x as f64, p.y as f64, p.z as f64])).collect(),
        edges: nav.edges().iter().map(|&[a, b]| (a as i64, b as i64)).collect(),
    };
    write_graph(&graph, &layout.graph_file(scene))
}

/// Writes the RIR heard at node `receiver` facing `heading` from the source above `source`.
pub fn write_scene_rir(
    layout: &Layout,
    scene: &str,
    receiver: u32,
    source: u32,
    heading: Heading,
    rir: &BinauralRir,
    sample_rate_hz: u32,
) -> Result<()> {
    let path = layout.rir_file(scene, receiver as i64, source as i64, heading);
    create_parent(&path)?;
    write_rir(&path, rir, sample_rate_hz)
}

/// Writes sound `name` to `sounds/1s_all/<name>.wav` (mono 32-bit float).
pub fn write_sound(layout: &Layout, name: &str, samples: &[f32], sample_rate_hz: u32) -> Result<()> {
    let path = layout.sounds_dir().join(format!("{name}.wav"));
    create_parent(&path)?;
    crate::audio::save_wav_f32(&path, &[samples], sample_rate_hz)
}

/// The length an RIR is written with: up to its last sample within `floor_db` of its peak
/// (at least one sample), so files hold the decay and not the trailing near-silence.
pub fn audible_len(rir: &BinauralRir, floor_db: f32) -> usize {
    let peak = rir.left.iter().chain(&rir.right).fold(0.0f32, |m, v| m.max(v.abs()));
    let floor = peak * 10f32.powf(floor_db / 20.0);
    let last = |x: &[f32]| x.iter().rposition(|v| v.abs() > floor).map_or(0, |i| i + 1);
    last(&rir.left).max(last(&rir.right)).max(1)
}
