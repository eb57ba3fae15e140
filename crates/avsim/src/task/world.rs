//! What the envs of a batch share: the configuration, the scene list and sounds, and the caches of
//! built scenes, per-goal data (distance fields, oracle tables, acoustic fields), rendered frames
//! and RIR / source spectra. Every cached value is a pure function of its key, so sharing never
//! changes what an env sees. Scene and goal contents are in [`super::assets`]; whole-scene work in
//! [`super::precompute`].

use super::assets::{GoalData, SceneAssets};
use super::config::{EnvConfig, Sensor, SoundSetting};
use super::episode::Episode;
use super::sources::{procedural_sounds_and_dataset, soundspaces_episodes};
use crate::acoustics::{AcousticConfig, AcousticField, FieldStore};
use crate::audio::{planned_rir_len, RirSpectrum, SegmentKey, SoundBank, SourceSpectrum, StepConvolver, RIR_LEN_STEPS};
use crate::cache::SharedCache;
use crate::error::{Error, Result};
use crate::maps::{EgoMap, EgoProjector};
use crate::math::Vec3;
use crate::nav::{Heading, OracleTable};
use crate::render::{CameraSpec, Frame};
use crate::scene::Scene;
use crate::soundspaces::data::SoundSpacesData;
use crate::split::Split;
use std::sync::Arc;

/// Key of a rendered frame: (scene index, node, heading).
pub type FrameKey = (u32, u32, u8);

/// Key of a binaural RIR spectrum: (scene index, goal node, receiver node, heading).
pub type RirKey = (u32, u32, u32, u8);

/// Resources shared by the envs of a batch.
pub struct World {
    /// The configuration every env runs.
    pub config: EnvConfig,
    /// Sensors produced, in canonical order.
    pub sensors: Vec<Sensor>,
    /// The camera.
    pub camera: CameraSpec,
    /// Acoustic simulation settings.
    pub acoustic: AcousticConfig,
    /// The sounds episodes draw from.
    pub sound_names: Vec<String>,
    /// Episodes from a dataset file or SoundSpaces split, if one was given.
    pub dataset: Option<Vec<Episode>>,
    /// The SoundSpaces split scenes, graphs and RIRs come from (`soundspaces-*` presets).
    pub soundspaces: Option<SoundSpacesData>,
    scene_names: Vec<String>,
    /// Scenes [`World::prepare_scene`] has prepared.
    pub(super) prepared: parking_lot::Mutex<std::collections::HashSet<u32>>,
    sound_bank: SoundBank,
    scenes: SharedCache<u32, SceneAssets>,
    goals: SharedCache<(u32, u32), GoalData>,
    frames: SharedCache<FrameKey, Frame>,
    /// Ego-maps of the frames (with the maps on): like the frames, pure functions of the pose.
    ego_maps: SharedCache<FrameKey, EgoMap>,
    ego_projector: Option<EgoProjector>,
    rirs: SharedCache<RirKey, RirSpectrum>,
    /// Source segment spectra by (sound, the convolver's RIR length, segment).
    sources: SharedCache<(u32, usize, SegmentKey), SourceSpectrum>,
    /// Planned convolvers by RIR length (one per step of [`planned_rir_len`]); envs take clones
    /// (the FFT plans are shared).
    convolvers: SharedCache<usize, StepConvolver>,
    /// Traced fields on disk ([`EnvConfig::cache_dir`]).
    field_store: Option<FieldStore>,
}

impl World {
    /// Validates the configuration, loads the dataset if any, and prepares empty caches.
    pub fn new(config: EnvConfig) -> Result<World> {
        config.validate()?;
        let camera = CameraSpec::new(config.width, config.height, config.hfov)?;
        let acoustic = AcousticConfig::preset(&config.acoustic_quality)?;
        let soundspaces = match (config.preset.soundspaces(), &config.data_root) {
            (Some(dataset), Some(root)) => {
                let split = crate::soundspaces::split_folder(config.split, config.sounds == SoundSetting::Heard);
                Some(SoundSpacesData::open(root, dataset, &split)?)
            }
            _ => None,
        };
        let (sound_bank, sound_names, mut dataset) = match &soundspaces {
            Some(data) => soundspaces_episodes(data)?,
            None => procedural_sounds_and_dataset(&config)?,
        };
        if let Some(benchmark) = config.benchmark {
            if config.split != Split::Train {
                dataset = Some(crate::task::benchmark::fixed_episodes(benchmark, config.split, &sound_names)?);
            }
        }
        let scene_names: Vec<String> = match &dataset {
            Some(episodes) => {
                let mut names: Vec<String> = episodes.iter().map(|e| e.scene.clone()).collect();
                names.sort();
                names.dedup();
                names
            }
            None if config.benchmark.is_some() => {
                config.benchmark.map(|b| b.homes()).transpose()?.map(|h| h.names(config.split)).unwrap_or_default()
            }
            None => {
                let preset = config.preset.procedural().unwrap_or(crate::scene::Preset::Replica);
                (0..config.num_scenes as u64)
                    .map(|k| format!("{}-{}", preset.name(), config.split.scene_seed(k)))
                    .collect()
            }
        };
        let mib = |n: usize| n.saturating_mul(1 << 20);
        let ego_projector = match super::env_maps::maps_on(&config) {
            true => Some(EgoProjector::new(&camera, super::assets::SENSOR_HEIGHT_M)?),
            false => None,
        };
        let world = World {
            sensors: config.active_sensors(),
            camera,
            acoustic,
            sound_names,
            dataset,
            soundspaces,
            prepared: Default::default(),
            sound_bank,
            scenes: SharedCache::new(scene_names.len()),
            scene_names,
            goals: SharedCache::new(config.field_cache_entries),
            frames: SharedCache::weighted(config.frame_cache_frames.max(1), mib(config.frame_cache_mb), Frame::bytes)?,
            ego_maps: SharedCache::new(config.frame_cache_frames.max(1)),
            ego_projector,
            rirs: SharedCache::weighted(
                config.rir_cache_entries.max(1),
                mib(config.rir_cache_mb),
                RirSpectrum::size_bytes,
            )?,
            sources: SharedCache::weighted(4096, mib(config.source_cache_mb), SourceSpectrum::size_bytes)?,
            convolvers: SharedCache::new(RIR_LEN_STEPS),
            field_store: config.cache_dir.as_deref().map(FieldStore::new),
            config,
        };
        Ok(world)
    }

    /// Cache statistics: (name, hits, misses, entries) of the frame, RIR-spectrum, goal (acoustic
    /// field) and source-segment caches, and with [`EnvConfig::cache_dir`] set of the field files
    /// ("field files": reads, traces; no entry count), for benchmarks and diagnostics.
    pub fn cache_stats(&self) -> Vec<(&'static str, u64, u64, usize)> {
        let row = |name, (hits, misses), len| (name, hits, misses, len);
        let mut stats = vec![
            row("frames", self.frames.stats(), self.frames.len()),
            row("rirs", self.rirs.stats(), self.rirs.len()),
            row("goals", self.goals.stats(), self.goals.len()),
            row("sources", self.sources.stats(), self.sources.len()),
        ];
        if let Some(store) = &self.field_store {
            stats.push(row("field files", store.stats(), 0));
        }
        stats
    }

    /// [`World::cache_stats`] as one line: `name hit% (entries)` per cache.
    pub fn cache_report(&self) -> String {
        self.cache_stats()
            .iter()
            .map(|(name, h, m, len)| {
                let rate = if h + m > 0 { 100.0 * *h as f64 / (h + m) as f64 } else { 0.0 };
                format!("{name} {rate:.0}% ({len})")
            })
            .collect::<Vec<_>>()
            .join(", ")
    }

    /// The episodes this world replays (a benchmark's fixed val/test episodes, a dataset file's,
    /// SoundSpaces' split), or `None` when its envs generate theirs.
    pub fn replayed_episodes(&self) -> Option<&[Episode]> {
        self.dataset.as_deref()
    }

    /// Whether an audio sensor is on, or the maps, which hear the intensity (acoustic fields are
    /// traced only then).
    pub fn hears(&self) -> bool {
        self.sensors.iter().any(|s| matches!(s, Sensor::Spectrogram | Sensor::Waveform))
            || super::env_maps::maps_on(&self.config)
    }

    /// Samples of every RIR at the configured rate: `max_duration_s · sample_rate`, rounded up.
    pub fn rir_len(&self) -> usize {
        (self.acoustic.max_duration_s * self.config.sample_rate as f32).ceil() as usize
    }

    /// Number of scenes episodes are drawn from.
    pub fn num_scenes(&self) -> usize {
        self.scene_names.len()
    }

    /// Names of the scenes episodes are drawn from, in index order.
    pub fn scene_names(&self) -> &[String] {
        &self.scene_names
    }

    /// Index of a scene name in this world.
    pub fn scene_index(&self, name: &str) -> Result<u32> {
        self.scene_names
            .iter()
            .position(|n| n == name)
            .map(|i| i as u32)
            .ok_or_else(|| Error::invalid("scene", name, "is not a scene of this environment"))
    }

    /// The scene with this index, built on first use.
    pub fn scene(&self, index: u32) -> Result<Arc<SceneAssets>> {
        self.scenes.get_or_try_insert(&index, || {
            let name = self
                .scene_names
                .get(index as usize)
                .ok_or_else(|| Error::invalid("scene index", index, "out of range"))?;
            match &self.soundspaces {
                Some(data) => {
                    let goals = self.dataset.iter().flatten().filter(|e| &e.scene == name).map(|e| e.goal_node);
                    SceneAssets::from_soundspaces(index, name, data, goals.collect())
                }
                None => SceneAssets::build(index, name, self.config.sources_per_scene),
            }
        })
    }

    /// Per-goal data for `goal` in `assets`, computed on first use.
    pub fn goal(&self, assets: &SceneAssets, goal: u32) -> Result<Arc<GoalData>> {
        self.goals.get_or_try_insert(&(assets.index, goal), || {
            let distances = assets.nav.geodesic_distances(goal)?;
            let oracle = OracleTable::new(&assets.nav, goal)?;
            let source =
                *assets.ears.get(goal as usize).ok_or_else(|| Error::invalid("goal_node", goal, "out of range"))?;
            let field = match self.hears() && self.soundspaces.is_none() {
                true => Some(self.trace_field(&assets.scene, source, &assets.ears)?),
                false => None,
            };
            let rir_len = match &field {
                Some(field) => planned_rir_len(field.longest_rir_samples(self.config.sample_rate), self.rir_len()),
                None => self.rir_len(),
            };
            Ok(GoalData { distances, oracle, field, rir_len })
        })
    }

    /// The acoustic field of `source` at `receivers`: from the disk cache when one is configured
    /// (and holds it), else traced.
    fn trace_field(&self, scene: &Scene, source: Vec3, receivers: &[Vec3]) -> Result<AcousticField> {
        match &self.field_store {
            Some(store) => Ok(store.trace(scene, source, receivers, &self.acoustic)?.0),
            None => AcousticField::trace(scene, source, receivers, &self.acoustic),
        }
    }

    /// Samples of sound `sound` (index into [`World::sound_names`]) at the configured rate, from
    /// the sound bank's cache (the one cache of sound samples).
    pub fn sound(&self, sound: u32) -> Result<Arc<[f32]>> {
        let name =
            self.sound_names.get(sound as usize).ok_or_else(|| Error::invalid("sound index", sound, "out of range"))?;
        self.sound_bank.samples(name, self.config.sample_rate)
    }

    /// Index of a sound name among [`World::sound_names`].
    pub fn sound_index(&self, name: &str) -> Result<u32> {
        self.sound_names
            .iter()
            .position(|n| n == name)
            .map(|i| i as u32)
            .ok_or_else(|| Error::invalid("sound", name, "is not a sound of this environment's setting"))
    }

    /// The frame seen from `node` facing `heading` (depth in metres), rendered on first use.
    pub fn frame(&self, assets: &SceneAssets, node: u32, heading: Heading) -> Result<Arc<Frame>> {
        self.frames.get_or_try_insert(&(assets.index, node, heading.index() as u8), || {
            let sensors = crate::render::Sensors {
                // The maps are projected from depth.
                depth: self.sensors.contains(&Sensor::Depth) || super::env_maps::maps_on(&self.config),
                rgb: self.sensors.contains(&Sensor::Rgb),
            };
            crate::render::render(&assets.scene, assets.ear(node)?, heading.yaw_deg(), &self.camera, sensors)
        })
    }

    /// The ego-map of the frame seen from `node` facing `heading` (maps on), from its cache: AV-WaN
    /// caches it beside the frame too (`EgoMap.get_observation`, `cache_egomap_observation`).
    pub fn ego_map(&self, assets: &SceneAssets, node: u32, heading: Heading) -> Result<Arc<EgoMap>> {
        let projector = self.ego_projector.as_ref().ok_or_else(|| Error::State("ego-map with the maps off".into()))?;
        self.ego_maps.get_or_try_insert(&(assets.index, node, heading.index() as u8), || {
            let frame = self.frame(assets, node, heading)?;
            let depth = frame.depth.as_deref().ok_or_else(|| Error::State("the frame has no depth".into()))?;
            let mut ego = EgoMap::new();
            projector.project(depth, &mut ego)?;
            Ok(ego)
        })
    }

    /// Spectrum of the binaural RIR from the goal's source to `node` facing `heading`.
    pub fn rir(
        &self,
        assets: &SceneAssets,
        goal: u32,
        goal_data: &GoalData,
        node: u32,
        heading: Heading,
        convolver: &mut StepConvolver,
    ) -> Result<Arc<RirSpectrum>> {
        self.rirs.get_or_try_insert(&(assets.index, goal, node, heading.index() as u8), || {
            if let Some(data) = &self.soundspaces {
                // SoundSpaces keeps the first second of each step's convolution, which with its
                // one-second clips (`1s_all`) depends only on the RIR's first `rir_len() ≥ 1 s`
                // samples; for longer sounds, reverberation past `rir_len()` is dropped.
                let len = self.rir_len();
                return match data.rir(&assets.name, node, goal, heading, self.config.sample_rate)? {
                    Some(rir) => {
                        let n = rir.left.len().min(len);
                        convolver.rir_spectrum(&rir.left[..n], &rir.right[..n])
                    }
                    None => convolver.rir_spectrum(&[0.0], &[0.0]),
                };
            }
            let field = goal_data.field.as_ref().ok_or_else(|| Error::State("no audio sensor is on".into()))?;
            let rir = field.binaural_rir(node as usize, heading.yaw_deg(), self.config.sample_rate)?;
            convolver.rir_spectrum(&rir.left, &rir.right)
        })
    }

    /// Spectrum of the source segment heard at second `t` of sound `sound`.
    pub fn source(&self, sound: u32, t: u64, convolver: &mut StepConvolver) -> Result<Arc<SourceSpectrum>> {
        let samples = self.sound(sound)?;
        // SoundSpaces plays second `t mod ⌊len / sr⌋` of a sound, with the reverberation of the
        // seconds before it but not of the loop's end (`_compute_audiogoal`): a one-second sound
        // is heard the same at every step. Our looped source agrees once `t` is folded so.
        let t = match &self.soundspaces {
            Some(_) => t % (samples.len() as u64 / self.config.sample_rate as u64).max(1),
            None => t,
        };
        let segment = convolver.segment_key(samples.len(), t);
        self.sources
            .get_or_try_insert(&(sound, convolver.rir_len(), segment), || convolver.source_spectrum(&samples, t))
    }

    /// A convolver for RIRs of up to `rir_len` samples at the configured rate (its FFTs planned
    /// once per length and shared, its buffers its own).
    pub fn convolver(&self, rir_len: usize) -> Result<StepConvolver> {
        let planned =
            self.convolvers.get_or_try_insert(&rir_len, || StepConvolver::new(self.config.sample_rate, rir_len))?;
        Ok(StepConvolver::clone(&planned))
    }
}
