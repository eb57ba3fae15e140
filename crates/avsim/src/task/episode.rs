//! Episodes: where the agent starts, where the sound is, which sound. Generated deterministically
//! with SoundSpaces' filters, or read from / written to JSON-lines dataset files.

use crate::error::{Error, Result};
use crate::nav::{Heading, NavGraph};
use rand::{Rng, RngExt};
use serde::{Deserialize, Serialize};
use std::io::{BufRead, Write};
use std::path::Path;

/// One navigation episode.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct Episode {
    /// Index in its stream or dataset.
    pub episode_id: u64,
    /// Scene name: `replica-<seed>` / `mp3d-<seed>` for procedural scenes.
    pub scene: String,
    /// Navigation node the agent starts on.
    pub start_node: u32,
    /// Starting heading index: yaw = 90° × heading.
    pub start_heading: u8,
    /// Node under the sound source (the source sits at ear height above it).
    pub goal_node: u32,
    /// Sound-bank name of the source sound.
    pub sound: String,
    /// Geodesic start–goal distance in metres.
    pub geodesic_distance_m: f32,
    /// Actions of the oracle from the start, including turns and the STOP.
    pub oracle_action_count: u32,
}

/// Shortest geodesic start–goal distance SoundSpaces asks for, metres.
pub const MIN_GEODESIC_M: f32 = 4.0;
/// Episodes whose geodesic/euclidean ratio is below this are mostly rejected (too straight).
pub const MIN_DISTANCE_RATIO: f32 = 1.1;
/// Share of too-straight episodes that are kept anyway (Habitat's ratio sample rate).
pub const STRAIGHT_EPISODE_KEEP_RATE: f32 = 0.2;

/// Start–goal geodesic distances a curriculum allows instead of SoundSpaces' filter, metres.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct DistanceRange {
    /// Shortest geodesic start–goal distance, metres (> 0).
    pub min_m: f32,
    /// Longest geodesic start–goal distance, metres (≥ `min_m`).
    pub max_m: f32,
}

impl DistanceRange {
    /// A range `[min_m, max_m]`; errors unless 0 < min_m ≤ max_m and both are finite.
    pub fn new(min_m: f32, max_m: f32) -> Result<DistanceRange> {
        if !(min_m.is_finite() && max_m.is_finite() && min_m > 0.0 && min_m <= max_m) {
            return Err(Error::invalid(
                "distance range",
                format!("({min_m}, {max_m})"),
                "expected finite metres with 0 < min ≤ max",
            ));
        }
        Ok(DistanceRange { min_m, max_m })
    }

    /// How far `d` lies outside the range, metres (0 inside).
    fn miss_m(&self, d: f32) -> f32 {
        (self.min_m - d).max(d - self.max_m).max(0.0)
    }
}

/// Draws an episode with goal `goal_node`, `goal_distances` its geodesic distance field.
///
/// Without `range`, filters as SoundSpaces did: geodesic distance above [`MIN_GEODESIC_M`] (scaled
/// down to half the farthest reachable node in scenes too small for it), and geodesic/euclidean
/// ratio above [`MIN_DISTANCE_RATIO`] except for a share [`STRAIGHT_EPISODE_KEEP_RATE`] of
/// episodes. With `range` (a distance curriculum), the start lies at a geodesic distance inside it,
/// or as close to it as the scene allows.
#[allow(clippy::too_many_arguments)]
pub fn sample_episode(
    rng: &mut impl Rng,
    episode_id: u64,
    scene: &str,
    nav: &NavGraph,
    goal_node: u32,
    goal_distances: &[f32],
    sound: &str,
    range: Option<DistanceRange>,
) -> Result<Episode> {
    let farthest = goal_distances.iter().copied().filter(|d| d.is_finite()).fold(0.0f32, f32::max);
    if farthest <= 0.0 {
        return Err(Error::invalid("goal_node", goal_node, format!("no other node of scene '{scene}' reaches it")));
    }
    let n = nav.num_nodes() as u32;
    if let Some(range) = range {
        let mut best: Option<(u32, f32)> = None;
        for _ in 0..256 {
            let start = rng.random_range(0..n);
            let d = goal_distances[start as usize];
            if !d.is_finite() || d <= 0.0 {
                continue;
            }
            if best.is_none_or(|(_, bd)| range.miss_m(d) < range.miss_m(bd)) {
                best = Some((start, d));
            }
            if range.miss_m(d) == 0.0 {
                break;
            }
        }
        let (start_node, d) = best.ok_or_else(|| {
            Error::invalid("goal_node", goal_node, format!("no start node reaches it in scene '{scene}'"))
        })?;
        return finish_episode(rng, episode_id, scene, nav, goal_node, sound, start_node, d);
    }
    let min_distance = MIN_GEODESIC_M.min(0.5 * farthest);
    let goal = nav.position(goal_node)?;
    let mut best: Option<(u32, f32)> = None;
    for _ in 0..256 {
        let start = rng.random_range(0..n);
        let d = goal_distances[start as usize];
        if !d.is_finite() || d < min_distance {
            continue;
        }
        if best.is_none_or(|(_, bd)| d > bd) {
            best = Some((start, d));
        }
        let p = nav.position(start)?;
        let euclidean = ((p.x - goal.x).powi(2) + (p.z - goal.z).powi(2)).sqrt().max(1e-6);
        if d / euclidean < MIN_DISTANCE_RATIO && rng.random::<f32>() > STRAIGHT_EPISODE_KEEP_RATE {
            continue;
        }
        best = Some((start, d));
        break;
    }
    let (start_node, geodesic_distance_m) = best.ok_or_else(|| {
        Error::invalid("goal_node", goal_node, format!("no start node at ≥ {min_distance} m in scene '{scene}'"))
    })?;
    finish_episode(rng, episode_id, scene, nav, goal_node, sound, start_node, geodesic_distance_m)
}

/// The episode from `start_node`: a random start heading and the oracle's action count.
#[allow(clippy::too_many_arguments)]
fn finish_episode(
    rng: &mut impl Rng,
    episode_id: u64,
    scene: &str,
    nav: &NavGraph,
    goal_node: u32,
    sound: &str,
    start_node: u32,
    geodesic_distance_m: f32,
) -> Result<Episode> {
    let start_heading = rng.random_range(0..4u8);
    let oracle_action_count = nav
        .oracle_action_count(start_node, Heading::new(start_heading)?, goal_node)?
        .ok_or_else(|| Error::invalid("goal_node", goal_node, format!("unreachable from node {start_node}")))?;
    Ok(Episode {
        episode_id,
        scene: scene.to_string(),
        start_node,
        start_heading,
        goal_node,
        sound: sound.to_string(),
        geodesic_distance_m,
        oracle_action_count,
    })
}

/// Writes episodes as JSON lines, one record per episode.
pub fn save_dataset(path: &Path, episodes: &[Episode]) -> Result<()> {
    let file = std::fs::File::create(path).map_err(|e| Error::io(path, e))?;
    let mut out = std::io::BufWriter::new(file);
    for episode in episodes {
        let line = serde_json::to_string(episode).map_err(|e| Error::format("dataset", path, e.to_string()))?;
        writeln!(out, "{line}").map_err(|e| Error::io(path, e))?;
    }
    out.flush().map_err(|e| Error::io(path, e))
}

/// Reads a JSON-lines episode file; blank lines are skipped, malformed ones name their line.
pub fn load_dataset(path: &Path) -> Result<Vec<Episode>> {
    let file = std::fs::File::open(path).map_err(|e| Error::io(path, e))?;
    parse_dataset(std::io::BufReader::new(file), path)
}

/// Reads JSON-lines episodes from `source` (read from `path`, which names it in errors) as
/// [`load_dataset`] does.
pub fn parse_dataset(source: impl BufRead, path: &Path) -> Result<Vec<Episode>> {
    let mut episodes = Vec::new();
    for (i, line) in source.lines().enumerate() {
        let line = line.map_err(|e| match e.kind() {
            std::io::ErrorKind::InvalidData => {
                Error::format("episode dataset", path, format!("line {}: not UTF-8 text", i + 1))
            }
            _ => Error::io(path, e),
        })?;
        if line.trim().is_empty() {
            continue;
        }
        let episode: Episode = serde_json::from_str(&line)
            .map_err(|e| Error::format("episode dataset", path, format!("line {}: {e}", i + 1)))?;
        if episode.start_heading > 3 {
            return Err(Error::format(
                "episode dataset",
                path,
                format!("line {}: start_heading {} is not in 0..=3", i + 1, episode.start_heading),
            ));
        }
        episodes.push(episode);
    }
    if episodes.is_empty() {
        return Err(Error::format("episode dataset", path, "no episodes"));
    }
    Ok(episodes)
}
