//! Procedural scenes written as SoundSpaces 1.0 data (`python -m avsim.export soundspaces`), so
//! that code built on SoundSpaces can train on avsim's scenes and acoustics: per split, scenes
//! with their mesh, graph and the RIRs of their episodes' goals (from every node, four headings),
//! the episodes as `<split>_telephone` (the heard sound) and `<split>_multiple` (the sound bank's
//! split), and the sounds. Reading it back with the `soundspaces-*` presets gives the same
//! episodes; the observations agree up to the RIRs' trimmed tails (`rir_floor_db`) and
//! SoundSpaces' playback of the sound (see `World::source`).

use super::config::{EnvConfig, ScenePreset, Sensor};
use super::episode::{rule, sample_episode, EpisodeDraw};
use super::world::World;
use crate::audio::SoundBank;
use crate::error::{Error, Result};
use crate::nav::Heading;
use crate::seed;
use crate::soundspaces::episodes::{write_split, SoundSpacesEpisode};
use crate::soundspaces::export::{audible_len, write_scene, write_scene_rir, write_sound};
use crate::soundspaces::rirs::BinauralRir;
use crate::soundspaces::{split_folder, Dataset, Layout};
use crate::split::Split;
use rand::{RngExt, SeedableRng};
use rand_chacha::ChaCha8Rng;
use rayon::prelude::*;
use std::path::{Path, PathBuf};

/// What an export writes.
#[derive(Clone, Debug, PartialEq)]
pub struct ExportSpec {
    /// Procedural family and SoundSpaces dataset (`replica`: 0.5 m grid, RIRs at 44.1 kHz; `mp3d`:
    /// 1.0 m, 16 kHz).
    pub dataset: Dataset,
    /// The splits written (each its own scenes and episodes).
    pub splits: Vec<Split>,
    /// Scenes per split.
    pub scenes_per_split: u32,
    /// Episodes per scene and split folder.
    pub episodes_per_scene: u32,
    /// Goals per scene: each costs `nodes × 4` RIR files.
    pub sources_per_scene: u32,
    /// Seed of the episodes and sounds drawn.
    pub seed: u64,
    /// Acoustic simulation quality of the RIRs (`fast` or `accurate`).
    pub acoustic_quality: String,
    /// RIRs are cut after their last sample within this many dB of their peak (negative).
    pub rir_floor_db: f32,
}

impl Default for ExportSpec {
    fn default() -> Self {
        ExportSpec {
            dataset: Dataset::Replica,
            splits: Split::ALL.to_vec(),
            scenes_per_split: 2,
            episodes_per_scene: 20,
            sources_per_scene: 2,
            seed: 0,
            acoustic_quality: "fast".into(),
            rir_floor_db: -80.0,
        }
    }
}

/// What one exported scene holds.
#[derive(Clone, Debug, PartialEq)]
pub struct ExportedScene {
    /// Split and scene name.
    pub split: Split,
    /// The scene's folder name (`replica-1000003`).
    pub name: String,
    /// Graph nodes.
    pub nodes: usize,
    /// RIR files written.
    pub rirs: usize,
    /// Bytes of RIR files written.
    pub rir_bytes: u64,
}

/// An export in progress: [`SoundSpacesExport::scenes`] lists the work, [`export_scene`]
/// writes one scene (call it for each, e.g. under a progress bar), [`finish`] the episodes and
/// sounds.
///
/// [`export_scene`]: SoundSpacesExport::export_scene
/// [`finish`]: SoundSpacesExport::finish
pub struct SoundSpacesExport {
    spec: ExportSpec,
    layout: Layout,
    worlds: Vec<(Split, World)>,
    /// Every episode drawn: its split, the episode with the heard sound, and its sound in the
    /// multiple-sound setting.
    episodes: Vec<(Split, SoundSpacesEpisode, String)>,
}

impl SoundSpacesExport {
    /// Prepares an export to `out` (SoundSpaces' `data/` folder; created if missing).
    pub fn new(out: impl Into<PathBuf>, spec: ExportSpec) -> Result<SoundSpacesExport> {
        if spec.scenes_per_split == 0 || spec.episodes_per_scene == 0 || spec.sources_per_scene == 0 {
            return Err(Error::invalid(
                "export",
                format!(
                    "{} scenes, {} episodes, {} sources",
                    spec.scenes_per_split, spec.episodes_per_scene, spec.sources_per_scene
                ),
                "scenes per split, episodes per scene and sources per scene must be ≥ 1",
            ));
        }
        if !(spec.rir_floor_db.is_finite() && spec.rir_floor_db < 0.0) {
            return Err(Error::invalid("rir_floor_db", spec.rir_floor_db, "must be a negative number of dB"));
        }
        let preset = match spec.dataset {
            Dataset::Replica => ScenePreset::Replica,
            Dataset::Mp3d => ScenePreset::Mp3d,
        };
        if spec.splits.is_empty() {
            return Err(Error::invalid("splits", "[]", "name at least one of train, val, test"));
        }
        let worlds = spec
            .splits
            .iter()
            .map(|&split| {
                let config = EnvConfig {
                    preset,
                    split,
                    sensors: vec![Sensor::Spectrogram],
                    sample_rate: spec.dataset.rir_sample_rate_hz(),
                    num_scenes: spec.scenes_per_split,
                    sources_per_scene: spec.sources_per_scene,
                    acoustic_quality: spec.acoustic_quality.clone(),
                    precompute: false,
                    ..EnvConfig::default()
                };
                Ok((split, World::new(config)?))
            })
            .collect::<Result<Vec<_>>>()?;
        let layout = Layout::new(out, spec.dataset);
        Ok(SoundSpacesExport { spec, layout, worlds, episodes: Vec::new() })
    }

    /// The scenes to export, as (split, scene index) pairs.
    pub fn scenes(&self) -> Vec<(Split, u32)> {
        let per_split = self.spec.scenes_per_split;
        self.spec.splits.iter().flat_map(|&s| (0..per_split).map(move |k| (s, k))).collect()
    }

    /// Writes scene `index` of `split`: mesh, graph, and the RIRs of its goals; draws its episodes.
    pub fn export_scene(&mut self, split: Split, index: u32) -> Result<ExportedScene> {
        let world = &self
            .worlds
            .iter()
            .find(|(s, _)| *s == split)
            .ok_or_else(|| Error::invalid("split", split.as_str(), "unknown"))?
            .1;
        let assets = world.scene(index)?;
        write_scene(&self.layout, &assets.name, &assets.scene.mesh, &assets.nav)?;
        let mut rng =
            ChaCha8Rng::seed_from_u64(seed::mix(self.spec.seed, split.scene_seed(index as u64), seed::EXPORT));
        let multiple: Vec<&str> = SoundBank::builtin().split(split);
        let mut goals = Vec::new();
        for e in 0..self.spec.episodes_per_scene {
            let id = self.episodes.len() as u64;
            let mut drawn = None;
            // The goals of the pool in turn, from this episode's, until one hosts an episode of
            // the rule.
            for g in 0..assets.source_nodes.len().max(1) * rule::START_RETRIES_PER_GOAL {
                let goal = assets.source_nodes[(e as usize + g) % assets.source_nodes.len()];
                let data = world.goal(&assets, goal)?;
                let draw = EpisodeDraw {
                    episode_id: id,
                    scene: &assets.name,
                    nav: &assets.nav,
                    goal_node: goal,
                    goal_distances: &data.distances,
                    sound: "telephone",
                };
                if let Some(episode) = sample_episode(&mut rng, draw)? {
                    drawn = Some(episode);
                    break;
                }
            }
            let episode = drawn.ok_or_else(|| {
                Error::invalid("scene", &assets.name, "hosts no episode of the episode rule (too small)")
            })?;
            let goal = episode.goal_node;
            let sound = multiple.get(rng.random_range(0..multiple.len().max(1))).copied().unwrap_or("telephone");
            let nav = &assets.nav;
            let at = |node: u32| -> Result<[f64; 3]> {
                let p = nav.position(node)?;
                Ok([p.x as f64, p.y as f64, p.z as f64])
            };
            let ss = SoundSpacesEpisode {
                episode_id: id.to_string(),
                scene: assets.name.clone(),
                start_position: at(episode.start_node)?,
                start_heading: Heading::new(episode.start_heading)?,
                goal_position: at(goal)?,
                sound: "telephone".into(),
                geodesic_distance_m: episode.geodesic_distance_m as f64,
                num_action: episode.oracle_action_count,
                origin: (PathBuf::new(), e as usize),
            };
            self.episodes.push((split, ss, sound.to_string()));
            goals.push(goal);
        }
        goals.sort_unstable();
        goals.dedup();
        let rate = self.spec.dataset.rir_sample_rate_hz();
        let (mut rirs, mut rir_bytes) = (0usize, 0u64);
        for goal in goals {
            let (samples, nodes, len) = world.goal_rirs(index, goal)?;
            let written: Vec<u64> = samples
                .par_chunks(2 * len)
                .enumerate()
                .map(|(p, chunk)| -> Result<u64> {
                    let (left, right) = chunk.split_at(len);
                    let mut rir = BinauralRir { left: left.to_vec(), right: right.to_vec() };
                    let n = audible_len(&rir, self.spec.rir_floor_db);
                    rir.left.truncate(n);
                    rir.right.truncate(n);
                    let heading = Heading::new((p % 4) as u8)?;
                    write_scene_rir(&self.layout, &assets.name, (p / 4) as u32, goal, heading, &rir, rate)?;
                    Ok(44 + 8 * n as u64)
                })
                .collect::<Result<_>>()?;
            rirs += nodes * 4;
            rir_bytes += written.iter().sum::<u64>();
        }
        Ok(ExportedScene { split, name: assets.name.clone(), nodes: assets.nav.num_nodes(), rirs, rir_bytes })
    }

    /// Writes the episodes (`<split>_telephone`, `<split>_multiple`) and the sounds they use.
    pub fn finish(self) -> Result<PathBuf> {
        let rate = self.spec.dataset.rir_sample_rate_hz();
        let mut sounds: Vec<String> = Vec::new();
        for &split in &self.spec.splits {
            for heard in [true, false] {
                let chosen: Vec<SoundSpacesEpisode> = self
                    .episodes
                    .iter()
                    .filter(|(s, _, _)| *s == split)
                    .map(|(_, e, multiple)| match heard {
                        true => e.clone(),
                        false => SoundSpacesEpisode { sound: multiple.clone(), ..e.clone() },
                    })
                    .collect();
                sounds.extend(chosen.iter().map(|e| e.sound.clone()));
                write_split(&self.layout, &split_folder(split, heard), &chosen)?;
            }
        }
        sounds.sort();
        sounds.dedup();
        for name in &sounds {
            let samples = SoundBank::builtin().samples(name, rate)?;
            write_sound(&self.layout, name, &samples, rate)?;
        }
        let rir_root = self.layout.rir_dir("");
        std::fs::create_dir_all(&rir_root).map_err(|e| Error::io(&rir_root, e))?;
        Ok(self.layout.root)
    }

    /// The data folder written to.
    pub fn root(&self) -> &Path {
        &self.layout.root
    }
}
