//! What the splits of a benchmark hold, for the docs' statistics table: homes, nodes, floor area,
//! and the distribution of start–goal geodesic distances and geodesic/Euclidean ratios.

use super::{episodes_of, Benchmark, TEST_EPISODE_COUNT};
use crate::error::{Error, Result};
use crate::split::Split;
use crate::task::assets::SceneAssets;
use serde::Serialize;
use std::collections::HashMap;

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

    #[test]
    fn summary_matches_numpy_percentiles() {
        let s = Summary::of(&[4.0, 1.0, 3.0, 2.0]);
        assert_eq!((s.mean, s.q1, s.median, s.q3), (2.5, 1.75, 2.5, 3.25));
    }
}
