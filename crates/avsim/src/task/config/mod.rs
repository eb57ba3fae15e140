//! What an environment simulates: task, scenes, sounds, sensors. Deserialised from any serde
//! format (JSON files and tests; the binding reads Python's keyword-argument dict directly) and
//! validated once, here, before anything is built: every error names the key and what is valid.

use crate::error::{Error, Result};
use crate::scene::Preset;
pub use crate::split::Split;
pub use crate::task::benchmark::Benchmark;
use serde::{Deserialize, Serialize};
use std::path::PathBuf;

mod choices;
pub use choices::{AutoresetMode, ScenePreset, Sensor, SoundSetting, TaskKind};

/// The full environment configuration. Every field has a default (SoundSpaces' AudioGoal agent:
/// depth + spectrogram, 128×128, 16 kHz, `replica` preset).
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields, default)]
pub struct EnvConfig {
    /// AudioGoal or AudioPointGoal.
    pub task: TaskKind,
    /// Scene family: procedural (`replica`, `mp3d`) or SoundSpaces data (`soundspaces-replica`,
    /// `soundspaces-mp3d`, read from `data_root`).
    pub preset: ScenePreset,
    /// SoundSpaces' `data/` folder, for the `soundspaces-*` presets: scenes, graphs, episodes
    /// (the split `<split>_telephone` for heard sounds, `<split>_multiple` for multiple),
    /// sounds and binaural RIRs (`docs/ARCHITECTURE.md`, "SoundSpaces data").
    pub data_root: Option<PathBuf>,
    /// Scene split.
    pub split: Split,
    /// Sound setting.
    pub sounds: SoundSetting,
    /// Observations returned. `pointgoal` is added automatically for AudioPointGoal.
    pub sensors: Vec<Sensor>,
    /// Image width in pixels.
    pub width: u32,
    /// Image height in pixels.
    pub height: u32,
    /// Horizontal field of view in degrees.
    pub hfov: f32,
    /// Audio sample rate in Hz. Left out of a config, the preset's own rate
    /// ([`ScenePreset::default_sample_rate_hz`]: 44.1 kHz for SoundSpaces' Replica RIRs, else 16 kHz).
    pub sample_rate: u32,
    /// Steps before truncation.
    pub max_steps: u32,
    /// Success radius, metres of geodesic distance: STOP succeeds on the goal node, or closer to it
    /// than this (strictly, as habitat-lab's `Success` measure). 0 (the default) is the goal node
    /// only: the DMTF authors' `SUCCESS_DISTANCE` 0.2 m on a 0.5 m / 1.0 m grid; SoundSpaces' and
    /// AV-WaN's AudioGoal configs use 1.0 m (one step on a 0.5 m grid, the goal node on a 1 m one).
    pub success_distance_m: f32,
    /// Weight of the distance term of the reward, per metre of geodesic distance gained: a step's
    /// reward is −0.01 + `distance_reward_scale` · (decrease in geodesic distance, m) + 10 on
    /// success. 1 (the default) is SoundSpaces' reward; AV-WaN's RL config sets
    /// `DISTANCE_REWARD_SCALE` 0.25.
    pub distance_reward_scale: f32,
    /// Base seed: env `i` draws its episode stream from `seed + i`.
    pub seed: u64,
    /// Report the oracle in the info: its next action (`oracle_action`), whether a STOP would succeed
    /// (`goal_reached`) and the action-map cell of its path (`oracle_waypoint`).
    pub oracle_actions: bool,
    /// Report the goal relative to the agent in the info (`goal_vector`: distance m, angle rad
    /// positive to the left): privileged ground truth for auxiliary losses, not an observation.
    pub goal_info: bool,
    /// A benchmark scene set (`replica`: 18 homes split 9 / 4 / 5; `mp3d`: 85 split 59 / 11 / 15):
    /// the env's scenes are the homes of its `split` (and `preset` and `num_scenes` are not used);
    /// val and test replay the benchmark's fixed episodes (`task::benchmark`), train draws new
    /// ones in the train homes. `None`: the first `num_scenes` procedural scenes of the split.
    pub benchmark: Option<Benchmark>,
    /// Number of procedural scenes of the split that episodes are drawn from (without `benchmark`).
    pub num_scenes: u32,
    /// Candidate sound-source nodes per scene: acoustic fields are traced once per source and
    /// reused across episodes, as SoundSpaces' precomputed goals are.
    pub sources_per_scene: u32,
    /// Episodes read from this JSON-lines file instead of generated (see [`super::episode`]).
    pub dataset: Option<PathBuf>,
    /// A folder of your own sounds with one subfolder per split (`train/`, `val/`, `test/`), each
    /// holding WAV files (any rate and channel count: mixed to mono, resampled to `sample_rate`).
    /// They join the sound bank as `user` sounds named by file stem; `sounds = "files"` makes
    /// episodes use those of the env's split.
    pub sound_dir: Option<PathBuf>,
    /// Folder of the on-disk cache of traced acoustic fields (`<cache_dir>/fields/`), so that a
    /// later run with the same scenes and configuration reads them instead of tracing them again
    /// (`acoustics::store`: checksummed; a corrupted or stale file is traced again and replaced).
    /// `None`: no disk cache. Nothing evicts files: delete the folder to reclaim its space
    /// (≈ 2.5 MB per source in the procedural homes).
    pub cache_dir: Option<PathBuf>,
    /// Acoustic simulation quality: `"fast"` (training) or `"accurate"` (validation).
    pub acoustic_quality: String,
    /// Autoreset behaviour of the batch.
    pub autoreset_mode: AutoresetMode,
    /// Rendered frames kept in the shared LRU cache.
    pub frame_cache_frames: usize,
    /// Binaural RIR spectra kept in the shared LRU cache.
    pub rir_cache_entries: usize,
    /// Acoustic fields (one per source) kept in memory.
    pub field_cache_entries: usize,
    /// Memory bound of the frame cache, MiB (frames are evicted least recently used first).
    pub frame_cache_mb: usize,
    /// Memory bound of the RIR-spectrum cache, MiB (one spectrum is 4·FFT size bytes: 128 KiB at
    /// 16 kHz, 353 KiB at 44.1 kHz, so the default 1024 MiB holds ~8,000 / ~2,900 of them).
    pub rir_cache_mb: usize,
    /// Memory bound of the source-segment spectrum cache, MiB (at most 4,096 spectra either way;
    /// one, mono, is 4·FFT size bytes: 128 KiB at 16 kHz, so the default 512 MiB holds all 4,096
    /// there, and ~1,500 at 44.1 kHz). Without it the cache grew with every new (sound, loop
    /// phase) a run heard, to ~1.4 GiB at 44.1 kHz: the soak (benchmarks/soak.py) saw RSS climb.
    pub source_cache_mb: usize,
    /// When a scene is first used, trace the acoustic fields of its whole source pool and render
    /// every (node, heading) frame, in parallel, before any env steps in it (the cost of first
    /// visits, paid once per scene at full parallelism instead of one env at a time).
    pub precompute: bool,
    /// Build AV-WaN's maps from what the agent perceives and observe them: `geometric_map`,
    /// `acoustic_map`, `action_map` (`docs/ARCHITECTURE.md`, "Maps and waypoints").
    pub maps: bool,
    /// Actions are cells of the 9 × 9 action map (AV-WaN's waypoints; 40, the centre, is STOP)
    /// that a planner walks to in low-level steps; turns the maps on.
    pub waypoints: bool,
    /// Training-time colouring of the sounds: each episode hears its sound at a level uniform in
    /// ± this many dB of the bank's (`audio::colour`). 0 (the default): as the bank holds it.
    pub augment_level_db: f32,
    /// The same for the spectral tilt, uniform in ± this many dB per octave about 1 kHz.
    pub augment_tilt_db_per_octave: f32,
    /// And a low-pass (24 dB per octave) whose corner is log-uniform between this (≥ 100 Hz, below
    /// the sample rate's Nyquist frequency) and 16 kHz, Hz (0: none).
    pub augment_lowpass_min_hz: f32,
    /// Test support: turns on the `test_probe` info field of the batch contract, which exists to
    /// show that a field added to the table reaches Python with no Python edit.
    #[cfg(feature = "test-support")]
    #[doc(hidden)]
    pub test_probe: bool,
}

impl Default for EnvConfig {
    fn default() -> Self {
        EnvConfig {
            task: TaskKind::AudioGoal,
            preset: ScenePreset::Replica,
            data_root: None,
            split: Split::Train,
            sounds: SoundSetting::Heard,
            sensors: vec![Sensor::Depth, Sensor::Spectrogram],
            width: 128,
            height: 128,
            hfov: 90.0,
            sample_rate: ScenePreset::Replica.default_sample_rate_hz(),
            max_steps: 500,
            success_distance_m: 0.0,
            distance_reward_scale: 1.0,
            seed: 0,
            oracle_actions: false,
            goal_info: false,
            benchmark: None,
            num_scenes: 8,
            sources_per_scene: 16,
            dataset: None,
            sound_dir: None,
            cache_dir: None,
            acoustic_quality: "fast".into(),
            autoreset_mode: AutoresetMode::NextStep,
            frame_cache_frames: 20_000,
            rir_cache_entries: 16_384,
            field_cache_entries: 256,
            frame_cache_mb: 1024,
            rir_cache_mb: 1024,
            source_cache_mb: 512,
            precompute: true,
            maps: false,
            waypoints: false,
            augment_level_db: 0.0,
            augment_tilt_db_per_octave: 0.0,
            augment_lowpass_min_hz: 0.0,
            #[cfg(feature = "test-support")]
            test_probe: false,
        }
    }
}

impl EnvConfig {
    /// Parses a JSON object (see [`EnvConfig::deserialize_validated`]).
    pub fn from_json(json: &str) -> Result<EnvConfig> {
        let mut deserializer = serde_json::Deserializer::from_str(json);
        let config = EnvConfig::deserialize_validated(&mut deserializer)?;
        deserializer.end().map_err(|e| Error::invalid("config", json, e.to_string()))?;
        Ok(config)
    }

    /// Reads a configuration from any serde format (a JSON string, a Python dict) and validates
    /// it. Unknown keys, wrong types and unknown names are errors naming the key (`sensors[1]`)
    /// and what would be valid; missing keys take their defaults.
    pub fn deserialize_validated<'de, D: serde::Deserializer<'de>>(deserializer: D) -> Result<EnvConfig> {
        let value = serde_json::Value::deserialize(deserializer)
            .map_err(|e| Error::invalid("config", "(top level)", e.to_string()))?;
        let rate_given = value.get("sample_rate").is_some_and(|v| !v.is_null());
        let mut config: EnvConfig = serde_path_to_error::deserialize(value).map_err(|e| {
            let key = match e.path().to_string() {
                root if root == "." => "(top level)".to_string(),
                path => format!("'{path}'"),
            };
            Error::invalid("config key", key, e.into_inner().to_string())
        })?;
        if !rate_given {
            // A SoundSpaces preset is heard at its dataset's RIR rate unless a rate is asked for
            // (an explicit one resamples the RIRs).
            config.sample_rate = config.preset.default_sample_rate_hz();
        }
        config.validate()?;
        Ok(config)
    }

    /// Every configuration key, sorted (the names of the fields above, from their serialisation,
    /// so the list cannot drift from the struct); the test-only `test_probe` is left out.
    pub fn keys() -> Vec<String> {
        let mut keys: Vec<String> = match serde_json::to_value(EnvConfig::default()) {
            Ok(serde_json::Value::Object(fields)) => fields.keys().cloned().collect(),
            _ => Vec::new(),
        };
        keys.retain(|k| k != "test_probe");
        keys.sort();
        keys
    }

    /// Checks ranges that types alone do not.
    pub fn validate(&self) -> Result<()> {
        if self.max_steps == 0 {
            return Err(Error::invalid("max_steps", self.max_steps, "must be ≥ 1"));
        }
        if !(self.success_distance_m.is_finite() && self.success_distance_m >= 0.0) {
            return Err(Error::invalid("success_distance_m", self.success_distance_m, "must be finite and ≥ 0 m"));
        }
        if !(self.distance_reward_scale.is_finite() && self.distance_reward_scale >= 0.0) {
            return Err(Error::invalid(
                "distance_reward_scale",
                self.distance_reward_scale,
                "must be finite and ≥ 0 (0: no distance reward)",
            ));
        }
        match (self.preset.soundspaces(), &self.data_root) {
            (Some(dataset), None) => {
                return Err(Error::invalid(
                    "preset",
                    format!("'{}'", self.preset.name()),
                    format!("needs data_root, SoundSpaces' data/ folder with {} scenes", dataset.name()),
                ))
            }
            (None, Some(root)) => {
                return Err(Error::invalid(
                    "data_root",
                    root.display(),
                    format!("is read by the soundspaces-* presets only, not '{}'", self.preset.name()),
                ))
            }
            (Some(_), Some(_)) if self.dataset.is_some() => {
                return Err(Error::invalid("dataset", "a file", "the soundspaces-* presets read their own episodes"))
            }
            (Some(_), Some(_)) if self.sounds == SoundSetting::Files => {
                return Err(Error::invalid("sounds", "'files'", "the soundspaces-* presets read sounds/1s_all/"))
            }
            _ => {}
        }
        if let Some(benchmark) = self.benchmark {
            let clash = match (self.preset.procedural(), &self.dataset) {
                (None, _) => Some(("preset", format!("'{}'", self.preset.name()))),
                (_, Some(path)) => Some(("dataset", path.display().to_string())),
                _ => None,
            };
            if let Some((key, value)) = clash {
                return Err(Error::invalid(
                    key,
                    value,
                    format!(
                        "cannot be combined with benchmark '{}', which brings its own homes and episodes",
                        benchmark.name()
                    ),
                ));
            }
        }
        if self.num_scenes == 0 && self.dataset.is_none() && self.data_root.is_none() {
            return Err(Error::invalid("num_scenes", self.num_scenes, "must be ≥ 1"));
        }
        if self.sources_per_scene == 0 {
            return Err(Error::invalid("sources_per_scene", self.sources_per_scene, "must be ≥ 1"));
        }
        crate::audio::check_sample_rate_named("sample_rate", self.sample_rate)?;
        if self.sounds == SoundSetting::Files && self.sound_dir.is_none() {
            return Err(Error::invalid(
                "sounds",
                "'files'",
                "needs sound_dir, a folder with train/ val/ test/ of WAV files",
            ));
        }
        if !matches!(self.acoustic_quality.as_str(), "fast" | "accurate") {
            return Err(Error::invalid("acoustic_quality", &self.acoustic_quality, "expected 'fast' or 'accurate'"));
        }
        if self.sensors.is_empty() && self.task == TaskKind::AudioGoal {
            return Err(Error::invalid("sensors", "[]", "at least one sensor is needed"));
        }
        for (name, mb) in [
            ("frame_cache_mb", self.frame_cache_mb),
            ("rir_cache_mb", self.rir_cache_mb),
            ("source_cache_mb", self.source_cache_mb),
        ] {
            if mb == 0 {
                return Err(Error::invalid(name, 0, "must be ≥ 1 MiB"));
            }
        }
        crate::render::CameraSpec::new(self.width, self.height, self.hfov)?;
        self.colour_jitter()?;
        Ok(())
    }

    /// How far an episode's sound colour may stray (`augment_level_db`,
    /// `augment_tilt_db_per_octave`, `augment_lowpass_min_hz`), checked.
    pub fn colour_jitter(&self) -> Result<crate::audio::ColourJitter> {
        crate::audio::ColourJitter::new(
            self.augment_level_db,
            self.augment_tilt_db_per_octave,
            self.augment_lowpass_min_hz,
        )?
        .below_nyquist(self.sample_rate)
    }

    /// Spacing of the navigation grid of this configuration's scenes, metres: the benchmark's
    /// preset, else the scene preset's (a SoundSpaces dataset's grid).
    pub fn grid_spacing_m(&self) -> f32 {
        match (self.benchmark, self.preset.procedural(), self.preset.soundspaces()) {
            (Some(b), _, _) => b.preset().grid_spacing_m(),
            (None, Some(p), _) => p.grid_spacing_m(),
            (None, None, Some(d)) => d.grid_spacing_m(),
            (None, None, None) => Preset::Replica.grid_spacing_m(),
        }
    }

    /// The sensors actually produced, in a fixed order (depth, rgb, spectrogram, waveform, pointgoal),
    /// without duplicates; AudioPointGoal always includes `pointgoal`.
    pub fn active_sensors(&self) -> Vec<Sensor> {
        let mut wanted = self.sensors.clone();
        if self.task == TaskKind::AudioPointGoal {
            wanted.push(Sensor::Pointgoal);
        }
        [Sensor::Depth, Sensor::Rgb, Sensor::Spectrogram, Sensor::Waveform, Sensor::Pointgoal]
            .into_iter()
            .filter(|s| wanted.contains(s))
            .collect()
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn unknown_keys_and_wrong_types_name_the_key() {
        let e = EnvConfig::from_json(r#"{"presett": "replica"}"#).unwrap_err().to_string();
        assert!(e.contains("presett"), "{e}");
        let e = EnvConfig::from_json(r#"{"width": "wide"}"#).unwrap_err().to_string();
        assert!(e.contains("wide") || e.contains("width"), "{e}");
        let e = EnvConfig::from_json(r#"{"sensors": ["depth", "smell"]}"#).unwrap_err().to_string();
        assert!(e.contains("smell"), "{e}");
        let e = EnvConfig::from_json(r#"{"split": "holdout"}"#).unwrap_err().to_string();
        assert!(e.contains("holdout"), "{e}");
        // The key, and what is valid, are named.
        let e = EnvConfig::from_json(r#"{"width": "wide"}"#).unwrap_err().to_string();
        assert!(e.contains("'width'") && e.contains("u32"), "{e}");
        let e = EnvConfig::from_json(r#"{"sensors": ["depth", "smell"]}"#).unwrap_err().to_string();
        assert!(e.contains("'sensors[1]'") && e.contains("spectrogram"), "{e}");
        let e = EnvConfig::from_json(r#"{"sample_rate": 1000}"#).unwrap_err().to_string();
        assert!(e.contains("sample_rate = 1000") && e.contains("8000"), "{e}");
        assert!(EnvConfig::from_json(r#"{"seed": 1} trailing"#).is_err());
    }

    #[test]
    fn the_key_list_is_what_deserialisation_accepts() {
        let keys = EnvConfig::keys();
        assert!(keys.len() >= 25 && keys.contains(&"data_root".to_string()), "{keys:?}");
        // serde's unknown-field error lists every accepted key: exactly ours (plus test_probe).
        let e = EnvConfig::from_json(r#"{"no_such_key": 1}"#).unwrap_err().to_string();
        for key in &keys {
            assert!(e.contains(&format!("`{key}`")), "{key} missing from {e}");
        }
    }

    #[test]
    fn soundspaces_presets_default_to_their_dataset_rate_and_an_explicit_rate_wins() {
        let rate = |json: &str| EnvConfig::from_json(json).unwrap().sample_rate;
        let replica = r#""preset": "soundspaces-replica", "data_root": "/d""#;
        assert_eq!(rate(&format!("{{{replica}}}")), 44_100);
        assert_eq!(rate(&format!("{{{replica}, \"sample_rate\": 16000}}")), 16_000);
        assert_eq!(rate(r#"{"preset": "soundspaces-mp3d", "data_root": "/d"}"#), 16_000);
        assert_eq!(rate(r#"{"preset": "replica"}"#), 16_000);
    }

    #[test]
    fn pointgoal_task_adds_its_sensor_once_in_canonical_order() {
        let c = EnvConfig::from_json(r#"{"task": "audiopointgoal", "sensors": ["spectrogram", "depth", "depth"]}"#)
            .unwrap();
        assert_eq!(c.active_sensors(), vec![Sensor::Depth, Sensor::Spectrogram, Sensor::Pointgoal]);
    }
}
