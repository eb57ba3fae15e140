//! The train / val / test split, shared by scenes (disjoint procedural seed ranges) and sounds
//! (the sound bank's heard / unheard sets).

use crate::error::{Error, Result};
use serde::{Deserialize, Serialize};

/// One part of the train / val / test split.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash, Serialize, Deserialize)]
#[serde(rename_all = "lowercase")]
pub enum Split {
    /// Training: scenes and sounds the agent learns from.
    Train,
    /// Validation: held out.
    Val,
    /// Test: held out (unheard sounds, unseen scenes).
    Test,
}

impl Split {
    /// The three parts, in order.
    pub const ALL: [Split; 3] = [Split::Train, Split::Val, Split::Test];

    /// Lower-case name as written in configs: `train`, `val`, `test`.
    pub fn as_str(self) -> &'static str {
        match self {
            Split::Train => "train",
            Split::Val => "val",
            Split::Test => "test",
        }
    }

    /// Parses `train`, `val` or `test`.
    pub fn parse(name: &str) -> Result<Split> {
        Split::ALL
            .into_iter()
            .find(|s| s.as_str() == name)
            .ok_or_else(|| Error::invalid("split", format!("'{name}'"), "expected 'train', 'val' or 'test'"))
    }

    /// The `k`-th procedural scene seed of this split. Splits use disjoint seed ranges.
    pub fn scene_seed(self, k: u64) -> u64 {
        let base = match self {
            Split::Train => 1_000_000,
            Split::Val => 2_000_000,
            Split::Test => 3_000_000,
        };
        base + k
    }
}

impl std::str::FromStr for Split {
    type Err = Error;
    fn from_str(s: &str) -> Result<Split> {
        Split::parse(s)
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn names_round_trip_and_scene_seed_ranges_are_disjoint() {
        for s in Split::ALL {
            assert_eq!(Split::parse(s.as_str()).unwrap(), s);
        }
        assert!(Split::parse("holdout").unwrap_err().to_string().contains("holdout"));
        let seeds = |s: Split| (0..1000).map(move |k| s.scene_seed(k));
        let train: std::collections::HashSet<u64> = seeds(Split::Train).collect();
        assert!(seeds(Split::Val).chain(seeds(Split::Test)).all(|s| !train.contains(&s)));
    }
}
