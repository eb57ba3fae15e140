//! What a scene and a goal hold once built: the scene with its navigation graph and candidate
//! source nodes ([`SceneAssets`]), and what every episode with the same goal shares
//! ([`GoalData`]). Built by the [`World`](super::World) on first use and kept in its caches.

use crate::acoustics::AcousticField;
use crate::error::{Error, Result};
use crate::math::Vec3;
use crate::nav::{NavConfig, NavGraph, OracleTable};
use crate::scene::{Preset, Scene};
use crate::soundspaces::data::SoundSpacesData;
use rand::{RngExt, SeedableRng};
use rand_chacha::ChaCha8Rng;

/// Height of the camera and ears above the floor, metres (the agent's sensor height).
pub const SENSOR_HEIGHT_M: f32 = 1.25;

/// A scene ready for episodes: mesh, navigation graph, candidate source nodes.
pub struct SceneAssets {
    /// Index of the scene in the world's scene list (a compact cache key).
    pub index: u32,
    /// Name, e.g. `replica-1000003`.
    pub name: String,
    /// The scene.
    pub scene: Scene,
    /// Its navigation graph.
    pub nav: NavGraph,
    /// Ear positions (node position + [`SENSOR_HEIGHT_M`]) of every node: the acoustic receivers.
    pub ears: Vec<Vec3>,
    /// Nodes that may hold the sound source.
    pub source_nodes: Vec<u32>,
}

impl SceneAssets {
    /// Builds procedural scene `name` (`<preset>-<seed>`) with `sources_per_scene` candidate
    /// source nodes drawn from its seed.
    pub fn build(index: u32, name: &str, sources_per_scene: u32) -> Result<SceneAssets> {
        let (preset, seed) = parse_scene_name(name)?;
        let scene = Scene::procedural(seed, preset)?;
        let nav = NavGraph::build(&scene, &NavConfig::for_preset(preset))?;
        let ears: Vec<Vec3> = nav.positions().iter().map(|&p| p + Vec3::Y * SENSOR_HEIGHT_M).collect();
        let mut rng = ChaCha8Rng::seed_from_u64(seed ^ 0x5eed_0f50_114c_e5a1);
        let n = nav.num_nodes() as u32;
        let mut source_nodes: Vec<u32> = (0..sources_per_scene.min(n)).map(|_| rng.random_range(0..n)).collect();
        source_nodes.sort_unstable();
        source_nodes.dedup();
        Ok(SceneAssets { index, name: name.to_string(), scene, nav, ears, source_nodes })
    }

    /// Builds SoundSpaces scene `name` of `data`: its mesh and graph; the episodes' goals are
    /// its source nodes.
    pub fn from_soundspaces(index: u32, name: &str, data: &SoundSpacesData, goals: Vec<u32>) -> Result<SceneAssets> {
        let scene = data.scene(name)?;
        let nav = data.graph(name)?.nav.clone();
        let ears: Vec<Vec3> = nav.positions().iter().map(|&p| p + Vec3::Y * SENSOR_HEIGHT_M).collect();
        let mut source_nodes = goals;
        source_nodes.sort_unstable();
        source_nodes.dedup();
        Ok(SceneAssets { index, name: name.to_string(), scene, nav, ears, source_nodes })
    }

    /// Ear (and camera) position above `node`, metres.
    pub fn ear(&self, node: u32) -> Result<Vec3> {
        self.ears
            .get(node as usize)
            .copied()
            .ok_or_else(|| Error::invalid("node", node, format!("scene '{}' has {} nodes", self.name, self.ears.len())))
    }
}

/// What every episode with the same goal shares.
pub struct GoalData {
    /// Geodesic distance of every node to the goal, metres.
    pub distances: Vec<f32>,
    /// Optimal next action from every (node, heading).
    pub oracle: OracleTable,
    /// Acoustic field of a source at ear height above the goal node, at every node
    /// (`None` when no audio sensor is on).
    pub field: Option<AcousticField>,
    /// RIR length (samples) the convolver of this goal's episodes is planned for: its field's
    /// longest RIR on the steps of [`planned_rir_len`](crate::audio::planned_rir_len), the full
    /// [`World::rir_len`](super::World::rir_len) without a field (SoundSpaces' RIRs, no audio).
    pub rir_len: usize,
}

/// Parses `replica-<seed>` / `mp3d-<seed>`.
pub fn parse_scene_name(name: &str) -> Result<(Preset, u64)> {
    let (preset, seed) = name
        .rsplit_once('-')
        .ok_or_else(|| Error::invalid("scene", name, "expected '<preset>-<seed>', e.g. 'replica-1000003'"))?;
    let preset: Preset = preset.parse()?;
    let seed: u64 = seed.parse().map_err(|_| Error::invalid("scene", name, "the seed after '-' must be an integer"))?;
    Ok((preset, seed))
}
