//! What the envs of a batch share: scenes with their navigation graphs, per-goal data (distance
//! fields, oracle tables, acoustic fields), and caches of rendered frames and RIR spectra.
//! Every cached value is a pure function of its key, so sharing never changes what an env sees.

use super::config::{EnvConfig, Sensor, SoundSetting, Split};
use super::episode::Episode;
use super::shared_cache::SharedCache;
use crate::acoustics::{AcousticConfig, AcousticField};
use crate::audio::{RirSpectrum, SegmentKey, SoundBank, SourceSpectrum, StepConvolver};
use crate::error::{Error, Result};
use crate::math::Vec3;
use crate::nav::{Heading, NavConfig, NavGraph, OracleTable};
use crate::render::{CameraSpec, Frame, FrameCache};
use crate::scene::{Preset, Scene};
use rand::{RngExt, SeedableRng};
use rand_chacha::ChaCha8Rng;
use std::sync::Arc;

/// Height of the camera and ears above the floor, metres (DESIGN §3).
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

/// What every episode with the same goal shares.
pub struct GoalData {
    /// Geodesic distance of every node to the goal, metres.
    pub distances: Vec<f32>,
    /// Optimal next action from every (node, heading).
    pub oracle: OracleTable,
    /// Acoustic field of a source at ear height above the goal node, at every node
    /// (`None` when no audio sensor is on).
    pub field: Option<AcousticField>,
}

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
    prepared: parking_lot::Mutex<std::collections::HashSet<u32>>,
    sound_bank: SoundBank,
    scenes: SharedCache<u32, SceneAssets>,
    goals: SharedCache<(u32, u32), GoalData>,
    frames: FrameCache<FrameKey>,
    rirs: SharedCache<RirKey, RirSpectrum>,
    sources: SharedCache<(u32, SegmentKey), SourceSpectrum>,
    sounds: SharedCache<u32, Arc<[f32]>>,
}

impl World {
    /// Validates the configuration, loads the dataset if any, and prepares empty caches.
    pub fn new(config: EnvConfig) -> Result<World> {
        config.validate()?;
        let camera = CameraSpec::new(config.width, config.height, config.hfov)?;
        let acoustic = match config.acoustic_quality.as_str() {
            "accurate" => AcousticConfig::accurate(),
            _ => AcousticConfig::fast(),
        };
        let sound_bank = SoundBank::new();
        let sound_names: Vec<String> = match config.sounds {
            SoundSetting::Heard => vec!["telephone".to_string()],
            SoundSetting::Multiple => sound_bank.split(config.split.into()).into_iter().map(str::to_string).collect(),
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
        let rir_entries = rir_capacity(&config, &acoustic)?;
        let num_scenes = scene_names.len();
        let world = World {
            sensors: config.active_sensors(),
            camera,
            acoustic,
            sound_names,
            dataset,
            scene_names,
            prepared: Default::default(),
            sound_bank,
            scenes: SharedCache::new(num_scenes),
            goals: SharedCache::new(config.field_cache_entries),
            frames: FrameCache::new(config.frame_cache_frames.max(1), config.frame_cache_mb.saturating_mul(1 << 20))?,
            rirs: SharedCache::new(rir_entries),
            sources: SharedCache::new(4096),
            sounds: SharedCache::new(256),
            config,
        };
        Ok(world)
    }

    /// Cache statistics: (name, hits, misses, entries) of the frame, RIR-spectrum, goal (acoustic
    /// field) and source-segment caches, for benchmarks and diagnostics.
    pub fn cache_stats(&self) -> Vec<(&'static str, u64, u64, usize)> {
        let (fh, fm) = (self.frames.hits(), self.frames.misses());
        let (rh, rm) = self.rirs.stats();
        let (gh, gm) = self.goals.stats();
        let (sh, sm) = self.sources.stats();
        vec![
            ("frames", fh, fm, self.frames.len()),
            ("rirs", rh, rm, self.rirs.len()),
            ("goals", gh, gm, self.goals.len()),
            ("sources", sh, sm, self.sources.len()),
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
            build_scene_assets(index, name, self.config.sources_per_scene)
        })
    }

    /// With [`EnvConfig::precompute`] on, the first call for a scene traces the acoustic fields of
    /// its source pool and renders all its (node, heading) frames, in parallel over sources and
    /// poses; later calls return at once. Call it outside any parallel loop over envs (the batch
    /// does, before stepping), so no env waits on another's first visit. Each part is skipped when
    /// its cache could not hold it, and nothing it computes changes what an env observes.
    pub fn prepare_scene(&self, index: u32) -> Result<()> {
        use rayon::prelude::*;
        if !self.config.precompute || !self.prepared.lock().insert(index) {
            return Ok(());
        }
        let assets = self.scene(index)?;
        let scenes = self.num_scenes().max(1);
        let hears = self.sensors.iter().any(|s| matches!(s, Sensor::Spectrogram | Sensor::Waveform));
        if hears && assets.source_nodes.len() * scenes <= self.config.field_cache_entries {
            assets.source_nodes.par_iter().try_for_each(|&goal| self.goal(&assets, goal).map(drop))?;
        }
        let sees = self.sensors.iter().any(|s| matches!(s, Sensor::Depth | Sensor::Rgb));
        let poses = assets.nav.num_nodes() * 4;
        let frame_bytes = self.camera.num_pixels()
            * (4 * usize::from(self.sensors.contains(&Sensor::Depth))
                + 3 * usize::from(self.sensors.contains(&Sensor::Rgb)));
        let fits = poses * scenes <= self.config.frame_cache_frames
            && (poses * scenes).saturating_mul(frame_bytes) <= self.config.frame_cache_mb.saturating_mul(1 << 20);
        if sees && fits {
            self.camera.rays();
            (0..poses).into_par_iter().try_for_each(|p| {
                let heading = Heading::new((p % 4) as u8)?;
                self.frame(&assets, (p / 4) as u32, heading).map(drop)
            })?;
        }
        Ok(())
    }

    /// Per-goal data for `goal` in `assets`, computed on first use.
    pub fn goal(&self, assets: &SceneAssets, goal: u32) -> Result<Arc<GoalData>> {
        self.goals.get_or_try_insert(&(assets.index, goal), || {
            let distances = assets.nav.geodesic_distances(goal)?;
            let oracle = OracleTable::new(&assets.nav, goal)?;
            let source =
                *assets.ears.get(goal as usize).ok_or_else(|| Error::invalid("goal_node", goal, "out of range"))?;
            let hears = self.sensors.iter().any(|s| matches!(s, Sensor::Spectrogram | Sensor::Waveform));
            let field = match hears {
                true => Some(AcousticField::trace(&assets.scene, source, &assets.ears, &self.acoustic)?),
                false => None,
            };
            Ok(GoalData { distances, oracle, field })
        })
    }

    /// Every binaural RIR of the source above `goal` in scene `scene`: `(num_nodes, 4 headings,
    /// 2 ears, L)` float32 samples at the configured rate, each zero-padded to
    /// `L = max_duration_s · sample_rate` (what SoundSpaces stores on disk per source; used by the
    /// peer reference benchmark). Computed in parallel; needs an audio sensor.
    pub fn goal_rirs(&self, scene: u32, goal: u32) -> Result<(Vec<f32>, usize, usize)> {
        use rayon::prelude::*;
        let assets = self.scene(scene)?;
        let goal_data = self.goal(&assets, goal)?;
        let field = goal_data.field.as_ref().ok_or_else(|| Error::State("no audio sensor is on".into()))?;
        let sr = self.config.sample_rate;
        let len = (self.acoustic.max_duration_s * sr as f32).ceil() as usize;
        let nodes = assets.nav.num_nodes();
        let mut out = vec![0.0f32; nodes * 4 * 2 * len];
        out.par_chunks_mut(2 * len).enumerate().try_for_each(|(p, chunk)| -> Result<()> {
            let heading = Heading::new((p % 4) as u8)?;
            let rir = field.binaural_rir(p / 4, heading.yaw_deg(), sr)?;
            let (left, right) = chunk.split_at_mut(len);
            for (o, x) in left.iter_mut().zip(&rir.left).chain(right.iter_mut().zip(&rir.right)) {
                *o = *x;
            }
            Ok(())
        })?;
        Ok((out, nodes, len))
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
        self.frames.get_or_render((assets.index, node, heading.index() as u8), || {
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

/// Entries of the RIR-spectrum cache: [`EnvConfig::rir_cache_entries`], fewer if the spectra
/// would exceed [`EnvConfig::rir_cache_mb`].
fn rir_capacity(config: &EnvConfig, acoustic: &AcousticConfig) -> Result<usize> {
    let rir_len = (acoustic.max_duration_s * config.sample_rate as f32).ceil() as usize;
    let fft_len = StepConvolver::new(config.sample_rate, rir_len.max(1))?.fft_len();
    // Two channels of fft_len / 2 + 1 complex f32 bins.
    let bytes = 2 * (fft_len / 2 + 1) * 8;
    Ok(config.rir_cache_entries.min(config.rir_cache_mb.saturating_mul(1 << 20) / bytes.max(1)).max(1))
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

fn build_scene_assets(index: u32, name: &str, sources_per_scene: u32) -> Result<SceneAssets> {
    let (preset, seed) = parse_scene_name(name)?;
    let scene = Scene::procedural(seed, preset)?;
    let nav = NavGraph::build(&scene, &NavConfig::with_spacing(preset.grid_spacing_m()))?;
    let ears: Vec<Vec3> = nav.positions().iter().map(|&p| p + Vec3::Y * SENSOR_HEIGHT_M).collect();
    let mut rng = ChaCha8Rng::seed_from_u64(seed ^ 0x5eed_0f50_114c_e5a1);
    let n = nav.num_nodes() as u32;
    let mut source_nodes: Vec<u32> = (0..sources_per_scene.min(n)).map(|_| rng.random_range(0..n)).collect();
    source_nodes.sort_unstable();
    source_nodes.dedup();
    Ok(SceneAssets { index, name: name.to_string(), scene, nav, ears, source_nodes })
}

impl SceneAssets {
    /// Ear (and camera) position above `node`, metres.
    pub fn ear(&self, node: u32) -> Result<Vec3> {
        self.ears
            .get(node as usize)
            .copied()
            .ok_or_else(|| Error::invalid("node", node, format!("scene '{}' has {} nodes", self.name, self.ears.len())))
    }
}

impl From<Split> for crate::audio::Split {
    fn from(split: Split) -> Self {
        match split {
            Split::Train => crate::audio::Split::Train,
            Split::Val => crate::audio::Split::Val,
            Split::Test => crate::audio::Split::Test,
        }
    }
}
