//! Episodes: where the agent starts, where the sound is, which sound. Generated deterministically
//! by one [`rule`] for every split, or read from / written to JSON-lines dataset files.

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

/// The episode rule of every generated episode, in every split: habitat-lab's PointNav episode
/// generator (`habitat/datasets/pointnav/pointnav_generator.py`, `generate_pointnav_episode` with
/// its defaults, and `is_compatible_episode`), which SoundSpaces' AudioNav episodes follow where its
/// paper and code are silent (`docs/ARCHITECTURE.md`, "The task"). The rule never relaxes itself:
/// a goal with no compatible start is skipped, and a home that cannot host the rule's episodes is
/// rejected where homes are chosen ([`super::benchmark`]).
pub mod rule {
    /// Shortest geodesic start–goal distance, metres (`closest_dist_limit`).
    pub const MIN_GEODESIC_M: f32 = 1.0;
    /// Longest geodesic start–goal distance, metres (`furthest_dist_limit`).
    pub const MAX_GEODESIC_M: f32 = 30.0;
    /// Episodes whose geodesic/Euclidean ratio is below this are thinned out
    /// (`geodesic_to_euclid_min_ratio`).
    pub const MIN_DISTANCE_RATIO: f32 = 1.1;
    /// Start positions tried per goal before another goal is drawn (`number_retries_per_target`).
    pub const START_RETRIES_PER_GOAL: usize = 10;
    /// Goals drawn for one episode before its home is declared unable to host the rule's episodes
    /// (habitat-lab's generator draws forever; a home that needs this many is rejected).
    pub const MAX_GOAL_DRAWS: usize = 1000;
    /// Start and goal further apart in height than this, metres, are on different floors.
    pub const MAX_FLOOR_GAP_M: f32 = 0.5;

    /// Probability of keeping an episode whose geodesic/Euclidean `ratio` lies below
    /// [`MIN_DISTANCE_RATIO`] (`_ratio_sample_rate`: 0.008 at ratio 1.0, 0.288 just below 1.1).
    pub fn straight_keep_probability(ratio: f32) -> f32 {
        20.0 * (ratio - 0.98) * (ratio - 0.98)
    }
}

/// Start–goal geodesic distances a curriculum allows instead of the episode rule, metres.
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

/// What an episode is drawn for: its id, scene, goal (with the goal's geodesic distance field) and
/// sound.
#[derive(Clone, Copy, Debug)]
pub struct EpisodeDraw<'a> {
    /// Index of the episode in its stream or dataset.
    pub episode_id: u64,
    /// Scene name.
    pub scene: &'a str,
    /// The scene's navigation graph.
    pub nav: &'a NavGraph,
    /// Node under the sound source.
    pub goal_node: u32,
    /// Geodesic distance of every node to `goal_node`, metres.
    pub goal_distances: &'a [f32],
    /// Sound-bank name of the source sound.
    pub sound: &'a str,
}

/// Tries to draw an episode of the [`rule`] for `draw`'s goal: up to
/// [`rule::START_RETRIES_PER_GOAL`] uniformly drawn start nodes, the first compatible one kept.
/// `Ok(None)` when none was: the caller draws another goal, as habitat-lab's generator does.
pub fn sample_episode(rng: &mut impl Rng, draw: EpisodeDraw) -> Result<Option<Episode>> {
    let nav = draw.nav;
    let goal = nav.position(draw.goal_node)?;
    let n = nav.num_nodes() as u32;
    for _ in 0..rule::START_RETRIES_PER_GOAL {
        let start = rng.random_range(0..n);
        let p = nav.position(start)?;
        if (p.y - goal.y).abs() > rule::MAX_FLOOR_GAP_M {
            continue;
        }
        let d = draw.goal_distances.get(start as usize).copied().unwrap_or(f32::INFINITY);
        if !(rule::MIN_GEODESIC_M..=rule::MAX_GEODESIC_M).contains(&d) {
            continue;
        }
        let euclidean = ((p.x - goal.x).powi(2) + (p.y - goal.y).powi(2) + (p.z - goal.z).powi(2)).sqrt();
        let ratio = d / euclidean.max(1e-6);
        if ratio < rule::MIN_DISTANCE_RATIO && rng.random::<f32>() > rule::straight_keep_probability(ratio) {
            continue;
        }
        return finish_episode(rng, draw, start, d).map(Some);
    }
    Ok(None)
}

/// Calls `try_goal` (which draws a goal and tries [`sample_episode`] for it) until it returns an
/// episode, at most [`rule::MAX_GOAL_DRAWS`] times; then `scene` is too small for the rule.
pub fn draw_until_hosted(scene: &str, mut try_goal: impl FnMut() -> Result<Option<Episode>>) -> Result<Episode> {
    for _ in 0..rule::MAX_GOAL_DRAWS {
        if let Some(episode) = try_goal()? {
            return Ok(episode);
        }
    }
    Err(Error::invalid(
        "scene",
        scene,
        format!("hosts no episode of the episode rule in {} goal draws (too small)", rule::MAX_GOAL_DRAWS),
    ))
}

/// Draws an episode whose start lies at a geodesic distance inside `range` (a distance
/// curriculum), or as close to it as the scene allows.
pub fn sample_episode_in_range(rng: &mut impl Rng, draw: EpisodeDraw, range: DistanceRange) -> Result<Episode> {
    let n = draw.nav.num_nodes() as u32;
    let mut best: Option<(u32, f32)> = None;
    for _ in 0..256 {
        let start = rng.random_range(0..n);
        let d = draw.goal_distances.get(start as usize).copied().unwrap_or(f32::INFINITY);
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
        Error::invalid("goal_node", draw.goal_node, format!("no start node reaches it in scene '{}'", draw.scene))
    })?;
    finish_episode(rng, draw, start_node, d)
}

/// The episode from `start_node`: a random start heading and the oracle's action count.
fn finish_episode(rng: &mut impl Rng, draw: EpisodeDraw, start_node: u32, geodesic_distance_m: f32) -> Result<Episode> {
    let start_heading = rng.random_range(0..4u8);
    let oracle_action_count =
        draw.nav.oracle_action_count(start_node, Heading::new(start_heading)?, draw.goal_node)?.ok_or_else(|| {
            Error::invalid("goal_node", draw.goal_node, format!("unreachable from node {start_node}"))
        })?;
    Ok(Episode {
        episode_id: draw.episode_id,
        scene: draw.scene.to_string(),
        start_node,
        start_heading,
        goal_node: draw.goal_node,
        sound: draw.sound.to_string(),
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
