//! The maps an env keeps when `maps` or `waypoints` is on (`docs/ARCHITECTURE.md`, "Maps and
//! waypoints"): whether a configuration has them, their sizes, the action count, and the per-env
//! state the waypoint step works on.

use super::assets::SENSOR_HEIGHT_M;
use super::config::EnvConfig;
use crate::error::Result;
use crate::maps::{AgentMaps, EgoProjector, MapSizes, ACTION_MAP_CELLS};
use crate::render::CameraSpec;
use rand::SeedableRng;
use rand_chacha::ChaCha8Rng;

/// Whether a configuration builds the maps: `maps` asks for them, `waypoints` needs them.
pub fn maps_on(config: &EnvConfig) -> bool {
    config.maps || config.waypoints
}

/// Number of actions under `config`: the four low-level actions, or the cells of the action map.
pub fn num_actions(config: &EnvConfig) -> usize {
    if config.waypoints {
        ACTION_MAP_CELLS
    } else {
        4
    }
}

/// AV-WaN's map sizes for `config`'s preset (Replica's at 0.5 m grids, MP3D's at 1.0 m).
pub fn map_sizes(config: &EnvConfig) -> MapSizes {
    // Every preset's spacing is one AV-WaN defines (checked by a test below).
    MapSizes::for_spacing(config.grid_spacing_m()).unwrap_or(MapSizes {
        stride: 5,
        internal: 500,
        geometric_crop: 200,
        acoustic_crop: 20,
    })
}

/// An env's maps and the random stream of AV-WaN's fallback moves.
#[derive(Clone, Debug)]
pub struct EnvMaps {
    /// The maps and the planner.
    pub maps: AgentMaps,
    pub(super) rng: ChaCha8Rng,
}

impl EnvMaps {
    /// Empty maps for `config` seen through `camera`, or `None` when the maps are off.
    pub(super) fn for_config(config: &EnvConfig, camera: &CameraSpec) -> Result<Option<Box<EnvMaps>>> {
        if !maps_on(config) {
            return Ok(None);
        }
        // The env projects nothing itself (the world's ego-maps are shared); the projector is for
        // standalone use of the maps.
        let projector = EgoProjector::new(camera, SENSOR_HEIGHT_M)?;
        let maps = AgentMaps::new(map_sizes(config), projector);
        Ok(Some(Box::new(EnvMaps { maps, rng: ChaCha8Rng::seed_from_u64(0) })))
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::task::config::{Benchmark, ScenePreset};

    #[test]
    fn every_preset_and_benchmark_has_av_wans_sizes() {
        for preset in
            [ScenePreset::Replica, ScenePreset::Mp3d, ScenePreset::SoundSpacesReplica, ScenePreset::SoundSpacesMp3d]
        {
            let config = EnvConfig { preset, ..EnvConfig::default() };
            assert!(MapSizes::for_spacing(config.grid_spacing_m()).is_ok(), "{preset:?}");
        }
        let mp3d = EnvConfig { preset: ScenePreset::Mp3d, ..EnvConfig::default() };
        assert_eq!(map_sizes(&mp3d).stride, 10);
        let benchmark = EnvConfig { benchmark: Some(Benchmark::Mp3d), ..EnvConfig::default() };
        assert_eq!(map_sizes(&benchmark).stride, 10, "the benchmark's homes decide the grid");
        assert_eq!(map_sizes(&EnvConfig::default()).stride, 5);
    }
}
