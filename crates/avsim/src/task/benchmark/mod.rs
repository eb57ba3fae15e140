//! Benchmark scene sets shaped like SoundSpaces' datasets (`docs/ARCHITECTURE.md`, "Benchmarks"):
//! `replica`, 18 procedural homes split 9 / 4 / 5 as SoundSpaces splits Replica, and `mp3d`, 85
//! larger multi-room homes on a 1 m grid split 59 / 11 / 15 as it splits Matterport3D.
//!
//! Homes are the accepted candidates of one seed stream, so every split is drawn from one size
//! distribution; they are then dealt to the splits so that the splits' mean start–goal geodesic
//! distances agree (stratified by size, then improved by swaps). Val and test episodes are fixed:
//! [`TEST_EPISODE_COUNT`] per split, a pure function of the benchmark, the split and the sound list
//! ([`fixed_episodes`]), written to files and checksummed by `python -m avsim.export benchmark`.
//! Everything here is deterministic and independent of threads and configuration.

use super::assets::SceneAssets;
use super::episode::{draw_until_hosted, sample_episode, Episode, EpisodeDraw};
use crate::error::{Error, Result};
use crate::scene::Preset;
use crate::seed;
use crate::split::Split;
use rand::{RngExt, SeedableRng};
use rand_chacha::ChaCha8Rng;
use serde::{Deserialize, Serialize};
use std::collections::HashMap;
use std::sync::OnceLock;

pub mod statistics;

/// Episodes of each evaluation split, as SoundSpaces' `TEST_EPISODE_COUNT`.
pub const TEST_EPISODE_COUNT: usize = 1000;

/// Candidate sound-source nodes per home that fixed episodes draw their goals from (the env's
/// default `sources_per_scene`, so an evaluation traces the same fields a run over the home would).
pub const SOURCES_PER_HOME: u32 = 16;

/// Episodes drawn per candidate home to measure its size (mean geodesic distance under the rule).
const SIZE_PROBE_EPISODES: u64 = 200;

/// A benchmark scene set.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash, Serialize, Deserialize)]
#[serde(rename_all = "lowercase")]
pub enum Benchmark {
    /// Replica-shaped: 18 apartments on a 0.5 m grid, split 9 / 4 / 5.
    Replica,
    /// Matterport3D-shaped: 85 multi-room houses on a 1 m grid, split 59 / 11 / 15.
    Mp3d,
}

impl Benchmark {
    /// Both benchmarks.
    pub const ALL: [Benchmark; 2] = [Benchmark::Replica, Benchmark::Mp3d];

    /// The name as written in configs.
    pub fn name(self) -> &'static str {
        match self {
            Benchmark::Replica => "replica",
            Benchmark::Mp3d => "mp3d",
        }
    }

    /// Parses `replica` or `mp3d`.
    pub fn parse(name: &str) -> Result<Benchmark> {
        Benchmark::ALL
            .into_iter()
            .find(|b| b.name() == name)
            .ok_or_else(|| Error::invalid("benchmark", format!("'{name}'"), "expected 'replica' or 'mp3d'"))
    }

    /// The procedural family its homes come from.
    pub fn preset(self) -> Preset {
        match self {
            Benchmark::Replica => Preset::Replica,
            Benchmark::Mp3d => Preset::Mp3d,
        }
    }

    /// Homes of train, val and test: SoundSpaces' splits of Replica (18 scenes) and Matterport3D
    /// (85 scenes).
    pub fn split_sizes(self) -> [usize; 3] {
        match self {
            Benchmark::Replica => [9, 4, 5],
            Benchmark::Mp3d => [59, 11, 15],
        }
    }

    /// Smallest floor area of an accepted home, m². The one knob that shapes the homes: chosen so
    /// that ss_baselines' random agent (success within 1 m, 500 steps) lands near AV-WaN's Random
    /// row on each benchmark's test episodes (`docs/BENCHMARKS.md`, "Benchmark scene sets and
    /// episodes").
    pub fn min_floor_area_m2(self) -> f32 {
        match self {
            Benchmark::Replica => 100.0,
            Benchmark::Mp3d => 500.0,
        }
    }

    /// Seed of candidate home `k`: one stream for all splits, disjoint from the per-split seed
    /// ranges of [`Split::scene_seed`].
    fn candidate_seed(self, k: u64) -> u64 {
        10_000_000 + k
    }

    /// Index of this benchmark in seed domains.
    fn id(self) -> u64 {
        match self {
            Benchmark::Replica => 1,
            Benchmark::Mp3d => 2,
        }
    }

    /// The benchmark's homes, derived on first use (a second or two) and kept for the process.
    pub fn homes(self) -> Result<&'static BenchmarkHomes> {
        static HOMES: [OnceLock<std::result::Result<BenchmarkHomes, String>>; 2] = [OnceLock::new(), OnceLock::new()];
        let slot = &HOMES[(self.id() - 1) as usize];
        slot.get_or_init(|| derive_homes(self).map_err(|e| e.to_string()))
            .as_ref()
            .map_err(|e| Error::State(format!("benchmark '{}': {e}", self.name())))
    }
}

/// One home of a benchmark.
#[derive(Clone, Debug, PartialEq, Serialize)]
pub struct Home {
    /// Scene name, `<preset>-<seed>`.
    pub name: String,
    /// Navigation nodes.
    pub nav_nodes: usize,
    /// Floor area inside the walls, m².
    pub floor_area_m2: f32,
    /// Mean start–goal geodesic distance of the rule's episodes in this home, metres (measured
    /// on [`SIZE_PROBE_EPISODES`] episodes; what the splits are balanced on).
    pub mean_geodesic_m: f32,
}

/// The homes of each split of a benchmark.
#[derive(Clone, Debug, PartialEq)]
pub struct BenchmarkHomes {
    splits: [Vec<Home>; 3],
}

impl BenchmarkHomes {
    /// The homes of `split`, in a fixed order.
    pub fn split(&self, split: Split) -> &[Home] {
        &self.splits[split_index(split)]
    }

    /// Scene names of `split`.
    pub fn names(&self, split: Split) -> Vec<String> {
        self.split(split).iter().map(|h| h.name.clone()).collect()
    }
}

pub(crate) fn split_index(split: Split) -> usize {
    match split {
        Split::Train => 0,
        Split::Val => 1,
        Split::Test => 2,
    }
}

/// Candidates in seed order, kept when large enough and able to host the rule's episodes, until
/// every split can be filled; then dealt to the splits.
fn derive_homes(benchmark: Benchmark) -> Result<BenchmarkHomes> {
    let sizes = benchmark.split_sizes();
    let wanted: usize = sizes.iter().sum();
    let mut accepted = Vec::with_capacity(wanted);
    let max_candidates = 50 * wanted as u64;
    let mut k = 0;
    while accepted.len() < wanted {
        if k == max_candidates {
            return Err(Error::State(format!(
                "only {} of {max_candidates} candidate homes host the episode rule with ≥ {} m² of floor",
                accepted.len(),
                benchmark.min_floor_area_m2()
            )));
        }
        if let Some(home) = candidate_home(benchmark, benchmark.candidate_seed(k))? {
            accepted.push(home);
        }
        k += 1;
    }
    Ok(BenchmarkHomes { splits: balance_splits(accepted, sizes) })
}

/// Candidate home `seed` if it is large enough and hosts the rule's episodes.
fn candidate_home(benchmark: Benchmark, seed: u64) -> Result<Option<Home>> {
    let name = format!("{}-{seed}", benchmark.preset().name());
    let assets = SceneAssets::build(0, &name, SOURCES_PER_HOME)?;
    let floor_area_m2: f32 = assets.scene.rooms.iter().map(|r| r.area_m2()).sum();
    if floor_area_m2 < benchmark.min_floor_area_m2() {
        return Ok(None);
    }
    let mut goals = GoalDistances::new(&assets);
    let mut rng = ChaCha8Rng::seed_from_u64(seed::mix(seed, benchmark.id(), seed::BENCHMARK));
    let mut total_m = 0.0f64;
    for k in 0..SIZE_PROBE_EPISODES {
        match draw_fixed(&assets, &mut goals, k, "telephone", &mut rng) {
            Ok(episode) => total_m += episode.geodesic_distance_m as f64,
            // A home in which the rule's episodes cannot be drawn is rejected, never relaxed for.
            Err(_) => return Ok(None),
        }
    }
    Ok(Some(Home {
        name,
        nav_nodes: assets.nav.num_nodes(),
        floor_area_m2,
        mean_geodesic_m: (total_m / SIZE_PROBE_EPISODES as f64) as f32,
    }))
}

/// Deals `homes` to splits of `sizes` so that the splits' mean home size (mean geodesic distance)
/// agrees: homes in decreasing size go to the split furthest below its share, then single swaps
/// between splits are made while they shrink the largest relative deviation from the overall mean.
fn balance_splits(mut homes: Vec<Home>, sizes: [usize; 3]) -> [Vec<Home>; 3] {
    homes.sort_by(|a, b| b.mean_geodesic_m.total_cmp(&a.mean_geodesic_m).then_with(|| a.name.cmp(&b.name)));
    let overall = homes.iter().map(|h| h.mean_geodesic_m as f64).sum::<f64>() / homes.len().max(1) as f64;
    let mut splits: [Vec<Home>; 3] = Default::default();
    for home in homes {
        // The split whose sum lags its share of the overall mean the most, among those not full.
        let s = (0..3)
            .filter(|&s| splits[s].len() < sizes[s])
            .min_by(|&a, &b| {
                let lag = |s: usize| {
                    let sum: f64 = splits[s].iter().map(|h| h.mean_geodesic_m as f64).sum();
                    (sum - overall * splits[s].len() as f64) / sizes[s] as f64
                };
                lag(a).total_cmp(&lag(b))
            })
            .unwrap_or(0);
        splits[s].push(home);
    }
    let deviation = |splits: &[Vec<Home>; 3]| -> f64 {
        splits
            .iter()
            .map(|hs| {
                let mean = hs.iter().map(|h| h.mean_geodesic_m as f64).sum::<f64>() / hs.len().max(1) as f64;
                ((mean - overall) / overall).abs()
            })
            .fold(0.0, f64::max)
    };
    let mut best = deviation(&splits);
    'improve: loop {
        for a in 0..3 {
            for b in a + 1..3 {
                for i in 0..splits[a].len() {
                    for j in 0..splits[b].len() {
                        swap_between(&mut splits, (a, i), (b, j));
                        let d = deviation(&splits);
                        if d + 1e-12 < best {
                            best = d;
                            continue 'improve;
                        }
                        swap_between(&mut splits, (a, i), (b, j));
                    }
                }
            }
        }
        break;
    }
    for split in &mut splits {
        split.sort_by(|a, b| a.name.cmp(&b.name));
    }
    splits
}

fn swap_between(splits: &mut [Vec<Home>; 3], (a, i): (usize, usize), (b, j): (usize, usize)) {
    let (left, right) = splits.split_at_mut(b);
    std::mem::swap(&mut left[a][i], &mut right[0][j]);
}

/// Geodesic distance fields of a home's pool goals, computed on first use.
struct GoalDistances<'a> {
    assets: &'a SceneAssets,
    fields: HashMap<u32, Vec<f32>>,
}

impl<'a> GoalDistances<'a> {
    fn new(assets: &'a SceneAssets) -> Self {
        GoalDistances { assets, fields: HashMap::new() }
    }

    fn get(&mut self, goal: u32) -> Result<&[f32]> {
        if !self.fields.contains_key(&goal) {
            let field = self.assets.nav.geodesic_distances(goal)?;
            self.fields.insert(goal, field);
        }
        Ok(self.fields.get(&goal).map(Vec::as_slice).unwrap_or(&[]))
    }
}

/// One episode of the rule in `assets` with goals from its source pool.
fn draw_fixed(
    assets: &SceneAssets,
    goals: &mut GoalDistances,
    episode_id: u64,
    sound: &str,
    rng: &mut ChaCha8Rng,
) -> Result<Episode> {
    draw_until_hosted(&assets.name, || {
        let goal = assets.source_nodes[rng.random_range(0..assets.source_nodes.len())];
        let draw = EpisodeDraw {
            episode_id,
            scene: &assets.name,
            nav: &assets.nav,
            goal_node: goal,
            goal_distances: goals.get(goal)?,
            sound,
        };
        sample_episode(rng, draw)
    })
}

/// The fixed episodes of `split` with sounds drawn from `sounds` (one for the heard setting):
/// [`TEST_EPISODE_COUNT`] of them, dealt round robin over the split's homes. Their seeds belong to
/// a domain of their own ([`seed::BENCHMARK`]), so no training stream draws them.
pub fn fixed_episodes(benchmark: Benchmark, split: Split, sounds: &[String]) -> Result<Vec<Episode>> {
    episodes_of(benchmark, split, sounds, TEST_EPISODE_COUNT)
}

pub(crate) fn episodes_of(benchmark: Benchmark, split: Split, sounds: &[String], count: usize) -> Result<Vec<Episode>> {
    if sounds.is_empty() {
        return Err(Error::invalid("sounds", "[]", "fixed episodes need at least one sound"));
    }
    let homes = benchmark.homes()?.split(split);
    let assets: Vec<SceneAssets> = homes
        .iter()
        .enumerate()
        .map(|(i, h)| SceneAssets::build(i as u32, &h.name, SOURCES_PER_HOME))
        .collect::<Result<_>>()?;
    let mut goals: Vec<GoalDistances> = assets.iter().map(GoalDistances::new).collect();
    let stream = seed::mix(benchmark.id(), split_index(split) as u64, seed::BENCHMARK);
    (0..count)
        .map(|k| {
            let home = k % assets.len();
            // The sound has a stream of its own, so that every sound setting's episode k has the
            // same start, goal and heading: settings compare episode by episode.
            let mut sound_rng = ChaCha8Rng::seed_from_u64(seed::mix(stream, k as u64, seed::BENCHMARK_SOUNDS));
            let sound = &sounds[sound_rng.random_range(0..sounds.len())];
            let mut rng = ChaCha8Rng::seed_from_u64(seed::mix(stream, k as u64, seed::BENCHMARK));
            draw_fixed(&assets[home], &mut goals[home], k as u64, sound, &mut rng)
        })
        .collect()
}

#[cfg(test)]
mod tests {
    use super::*;

    fn home(name: &str, m: f32) -> Home {
        Home { name: name.into(), nav_nodes: 1, floor_area_m2: 1.0, mean_geodesic_m: m }
    }

    #[test]
    fn balancing_fills_every_split_and_evens_the_means() {
        let homes: Vec<Home> = (0..18).map(|i| home(&format!("h{i:02}"), 2.0 + i as f32)).collect();
        let splits = balance_splits(homes, [9, 4, 5]);
        assert_eq!([splits[0].len(), splits[1].len(), splits[2].len()], [9, 4, 5]);
        let mean = |hs: &[Home]| hs.iter().map(|h| h.mean_geodesic_m as f64).sum::<f64>() / hs.len() as f64;
        let overall = (2.0 + 19.0) / 2.0;
        for s in &splits {
            assert!((mean(s) - overall).abs() / overall < 0.02, "{} vs {overall}", mean(s));
        }
        let mut names: Vec<&str> = splits.iter().flatten().map(|h| h.name.as_str()).collect();
        names.sort();
        names.dedup();
        assert_eq!(names.len(), 18, "every home in exactly one split");
    }

    #[test]
    fn names_parse_and_unknown_ones_are_named() {
        for b in Benchmark::ALL {
            assert_eq!(Benchmark::parse(b.name()).unwrap(), b);
        }
        assert!(Benchmark::parse("gibson").unwrap_err().to_string().contains("gibson"));
    }
}
