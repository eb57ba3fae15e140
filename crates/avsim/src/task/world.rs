//! What the envs of a batch share: the configuration, the scene list and sounds, and the caches of
//! built scenes, per-goal data (distance fields, oracle tables, acoustic fields), rendered frames
//! and RIR / source spectra. Every cached value is a pure function of its key, so sharing never
//! changes what an env sees. Scene and goal contents are in [`super::assets`]; whole-scene work in
//! [`super::precompute`].

use super::assets::{parse_scene_name, GoalData, SceneAssets};
use super::config::{EnvConfig, Sensor, SoundSetting};
use super::episode::Episode;
use crate::acoustics::{AcousticConfig, AcousticField};
use crate::audio::{RirSpectrum, SegmentKey, SoundBank, SourceSpectrum, StepConvolver};
use crate::cache::SharedCache;
use crate::error::{Error, Result};
use crate::nav::{Heading, OracleTable};
use crate::render::{CameraSpec, Frame};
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
    /// Episodes from a dataset file, if one was given.
    pub dataset: Option<Vec<Episode>>,
    scene_names: Vec<String>,
    /// Scenes [`World::prepare_scene`] has prepared.
    pub(super) prepared: parking_lot::Mutex<std::collections::HashSet<u32>>,
    sound_bank: SoundBank,
    scenes: SharedCache<u32, SceneAssets>,
    goals: SharedCache<(u32, u32), GoalData>,
    frames: SharedCache<FrameKey, Frame>,
    rirs: SharedCache<RirKey, RirSpectrum>,
    sources: SharedCache<(u32, SegmentKey), SourceSpectrum>,
    sounds: SharedCache<u32, Arc<[f32]>>,
}

impl World {
    /// Validates the configuration, loads the dataset if any, and prepares empty caches.
    pub fn new(config: EnvConfig) -> Result<World> {
        config.validate()?;
        let camera = CameraSpec::new(config.width, config.height, config.hfov)?;
        let acoustic = AcousticConfig::preset(&config.acoustic_quality)?;
        let mut sound_bank = SoundBank::new();
        let user_sounds = match &config.sound_dir {
            Some(dir) => sound_bank.add_wav_dir(dir)?,
            None => Default::default(),
        };
        let sound_names: Vec<String> = match config.sounds {
            SoundSetting::Heard => vec!["telephone".to_string()],
            SoundSetting::Multiple => sound_bank
                .split(config.split)
                .into_iter()
                .filter(|name| sound_bank.info(name).is_ok_and(|info| info.category != "user"))
                .map(str::to_string)
                .collect(),
            SoundSetting::Files => {
                let index = Split::ALL.iter().position(|s| *s == config.split).unwrap_or(0);
                let names = user_sounds[index].clone();
                if names.is_empty() {
                    let dir =
                        config.sound_dir.as_deref().unwrap_or(std::path::Path::new("")).join(config.split.as_str());
                    return Err(Error::invalid("sound_dir", dir.display(), "holds no .wav file for this split"));
                }
                names
            }
        };
        let dataset = match &config.dataset {
            Some(path) => Some(super::episode::load_dataset(path)?),
            None => None,
        };
        let scene_names: Vec<String> = match &dataset {
            Some(episodes) => {
                let mut names: Vec<String> = episodes.iter().map(|e| e.scene.clone()).collect();
                names.sort();
                names.dedup();
                names
            }
            None => (0..config.num_scenes as u64)
                .map(|k| format!("{}-{}", config.preset.name(), config.split.scene_seed(k)))
                .collect(),
        };
        if let Some(episodes) = &dataset {
            for e in episodes {
                if sound_bank.info(&e.sound).is_err() {
                    return Err(Error::invalid("dataset sound", &e.sound, "is not in the sound bank"));
                }
                parse_scene_name(&e.scene)?;
            }
        }
        let mib = |n: usize| n.saturating_mul(1 << 20);
        let world = World {
            sensors: config.active_sensors(),
            camera,
            acoustic,
            sound_names,
            dataset,
            prepared: Default::default(),
            sound_bank,
            scenes: SharedCache::new(scene_names.len()),
            scene_names,
            goals: SharedCache::new(config.field_cache_entries),
            frames: SharedCache::weighted(config.frame_cache_frames.max(1), mib(config.frame_cache_mb), Frame::bytes)?,
            rirs: SharedCache::weighted(
                config.rir_cache_entries.max(1),
                mib(config.rir_cache_mb),
                RirSpectrum::size_bytes,
            )?,
            sources: SharedCache::weighted(4096, mib(config.source_cache_mb), SourceSpectrum::size_bytes)?,
            sounds: SharedCache::new(256),
            config,
        };
        Ok(world)
    }

    /// Cache statistics: (name, hits, misses, entries) of the frame, RIR-spectrum, goal (acoustic
    /// field) and source-segment caches, for benchmarks and diagnostics.
    pub fn cache_stats(&self) -> Vec<(&'static str, u64, u64, usize)> {
        let row = |name, (hits, misses), len| (name, hits, misses, len);
        vec![
            row("frames", self.frames.stats(), self.frames.len()),
            row("rirs", self.rirs.stats(), self.rirs.len()),
            row("goals", self.goals.stats(), self.goals.len()),
            row("sources", self.sources.stats(), self.sources.len()),
        ]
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

    /// Whether an audio sensor is on (acoustic fields are traced only then).
    pub fn hears(&self) -> bool {
        self.sensors.iter().any(|s| matches!(s, Sensor::Spectrogram | Sensor::Waveform))
    }

    /// Samples of every RIR at the configured rate: `max_duration_s · sample_rate`, rounded up.
    pub fn rir_len(&self) -> usize {
        (self.acoustic.max_duration_s * self.config.sample_rate as f32).ceil() as usize
    }

    /// Number of scenes episodes are drawn from.
    pub fn num_scenes(&self) -> usize {
        self.scene_names.len()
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
            SceneAssets::build(index, name, self.config.sources_per_scene)
        })
    }

    /// Per-goal data for `goal` in `assets`, computed on first use.
    pub fn goal(&self, assets: &SceneAssets, goal: u32) -> Result<Arc<GoalData>> {
        self.goals.get_or_try_insert(&(assets.index, goal), || {
            let distances = assets.nav.geodesic_distances(goal)?;
            let oracle = OracleTable::new(&assets.nav, goal)?;
            let source =
                *assets.ears.get(goal as usize).ok_or_else(|| Error::invalid("goal_node", goal, "out of range"))?;
            let field = match self.hears() {
                true => Some(AcousticField::trace(&assets.scene, source, &assets.ears, &self.acoustic)?),
                false => None,
            };
            Ok(GoalData { distances, oracle, field })
        })
    }

    /// Samples of sound `sound` (index into [`World::sound_names`]) at the configured rate.
    pub fn sound(&self, sound: u32) -> Result<Arc<Arc<[f32]>>> {
        self.sounds.get_or_try_insert(&sound, || {
            let name = self
                .sound_names
                .get(sound as usize)
                .ok_or_else(|| Error::invalid("sound index", sound, "out of range"))?;
            self.sound_bank.samples(name, self.config.sample_rate)
        })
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
                depth: self.sensors.contains(&Sensor::Depth),
                rgb: self.sensors.contains(&Sensor::Rgb),
            };
            crate::render::render(&assets.scene, assets.ear(node)?, heading.yaw_deg(), &self.camera, sensors)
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
            let field = goal_data.field.as_ref().ok_or_else(|| Error::State("no audio sensor is on".into()))?;
            let rir = field.binaural_rir(node as usize, heading.yaw_deg(), self.config.sample_rate)?;
            convolver.rir_spectrum(&rir.left, &rir.right)
        })
    }

    /// Spectrum of the source segment heard at second `t` of sound `sound`.
    pub fn source(&self, sound: u32, t: u64, convolver: &mut StepConvolver) -> Result<Arc<SourceSpectrum>> {
        let samples = self.sound(sound)?;
        let segment = convolver.segment_key(samples.len(), t);
        self.sources.get_or_try_insert(&(sound, segment), || convolver.source_spectrum(&samples, t))
    }
}

// The sound bank still has its own split type; scenes and sounds share one once it uses
// `crate::split::Split` too.
