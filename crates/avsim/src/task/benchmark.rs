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

fn split_index(split: Split) -> usize {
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

fn episodes_of(benchmark: Benchmark, split: Split, sounds: &[String], count: usize) -> Result<Vec<Episode>> {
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

/// Mean and quartiles of a sample.
#[derive(Clone, Copy, Debug, PartialEq, Serialize)]
pub struct Summary {
    /// Mean.
    pub mean: f64,
    /// First quartile.
    pub q1: f64,
    /// Median.
    pub median: f64,
    /// Third quartile.
    pub q3: f64,
}

impl Summary {
    /// Summary of `values` (linear interpolation between order statistics, as numpy's default).
    pub fn of(values: &[f64]) -> Summary {
        let mut v = values.to_vec();
        v.sort_by(f64::total_cmp);
        let q = |p: f64| -> f64 {
            if v.is_empty() {
                return f64::NAN;
            }
            let x = p * (v.len() - 1) as f64;
            let (i, f) = (x.floor() as usize, x - x.floor());
            v[i] + f * (v[(i + 1).min(v.len() - 1)] - v[i])
        };
        let mean = v.iter().sum::<f64>() / v.len().max(1) as f64;
        Summary { mean, q1: q(0.25), median: q(0.5), q3: q(0.75) }
    }
}

/// What one split of a benchmark holds, for the docs' statistics table.
#[derive(Clone, Debug, PartialEq, Serialize)]
pub struct SplitStatistics {
    /// The split.
    pub split: Split,
    /// Homes.
    pub homes: usize,
    /// Navigation nodes over all its homes.
    pub nav_nodes: usize,
    /// Mean floor area of a home, m².
    pub mean_floor_area_m2: f64,
    /// Episodes the distances are taken over: the fixed episodes of val and test, as many drawn
    /// the same way in the train homes.
    pub episodes: usize,
    /// Start–goal geodesic distance, metres.
    pub geodesic_m: Summary,
    /// Geodesic / Euclidean start–goal distance.
    pub geodesic_to_euclidean: Summary,
}

/// Statistics of every split of `benchmark` (heard sound).
pub fn statistics(benchmark: Benchmark) -> Result<Vec<SplitStatistics>> {
    let homes = benchmark.homes()?;
    Split::ALL
        .into_iter()
        .map(|split| {
            let episodes = episodes_of(benchmark, split, &["telephone".to_string()], TEST_EPISODE_COUNT)?;
            let hs = homes.split(split);
            let mut navs = HashMap::new();
            for h in hs {
                navs.insert(h.name.clone(), SceneAssets::build(0, &h.name, 1)?.nav);
            }
            let mut geodesic = Vec::with_capacity(episodes.len());
            let mut ratio = Vec::with_capacity(episodes.len());
            for e in &episodes {
                let nav =
                    navs.get(&e.scene).ok_or_else(|| Error::invalid("scene", &e.scene, "not a benchmark home"))?;
                let (s, g) = (nav.position(e.start_node)?, nav.position(e.goal_node)?);
                let euclidean = ((s.x - g.x).powi(2) + (s.y - g.y).powi(2) + (s.z - g.z).powi(2)).sqrt();
                geodesic.push(e.geodesic_distance_m as f64);
                ratio.push((e.geodesic_distance_m / euclidean.max(1e-6)) as f64);
            }
            Ok(SplitStatistics {
                split,
                homes: hs.len(),
                nav_nodes: hs.iter().map(|h| h.nav_nodes).sum(),
                mean_floor_area_m2: hs.iter().map(|h| h.floor_area_m2 as f64).sum::<f64>() / hs.len().max(1) as f64,
                episodes: episodes.len(),
                geodesic_m: Summary::of(&geodesic),
                geodesic_to_euclidean: Summary::of(&ratio),
            })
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
    fn summary_matches_numpy_percentiles() {
        let s = Summary::of(&[4.0, 1.0, 3.0, 2.0]);
        assert_eq!((s.mean, s.q1, s.median, s.q3), (2.5, 1.75, 2.5, 3.25));
    }

    #[test]
    fn names_parse_and_unknown_ones_are_named() {
        for b in Benchmark::ALL {
            assert_eq!(Benchmark::parse(b.name()).unwrap(), b);
        }
        assert!(Benchmark::parse("gibson").unwrap_err().to_string().contains("gibson"));
    }
}
