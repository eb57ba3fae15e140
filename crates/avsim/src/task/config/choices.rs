//! The choices a configuration names: the task, the sound setting, where scenes come from, the
//! autoreset mode and the sensors (each as users write it in a config).

use crate::scene::Preset;
use serde::{Deserialize, Serialize};

/// The two SoundSpaces 1.0 tasks.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "lowercase")]
pub enum TaskKind {
    /// Find the sound source from what the agent sees and hears.
    AudioGoal,
    /// AudioGoal plus the goal's polar coordinates as an observation.
    AudioPointGoal,
}

/// Which sounds episodes use.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "lowercase")]
pub enum SoundSetting {
    /// One telephone sound, the same in every split (SoundSpaces' `train_telephone`).
    Heard,
    /// The sound bank's split matching the scene split: val/test sounds are unheard in training.
    Multiple,
    /// Your own recordings: the WAV files in `sound_dir/<split>/` for the env's split.
    Files,
}

/// Where an environment's scenes come from: procedural homes, or SoundSpaces 1.0 data (real
/// scenes, their graphs, episodes and precomputed binaural RIRs) under `data_root`.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Serialize, Deserialize)]
pub enum ScenePreset {
    /// Procedural apartments like Replica's (0.5 m grid).
    #[serde(rename = "replica")]
    Replica,
    /// Procedural houses like Matterport3D's (1.0 m grid).
    #[serde(rename = "mp3d")]
    Mp3d,
    /// SoundSpaces' Replica data (44.1 kHz RIRs).
    #[serde(rename = "soundspaces-replica")]
    SoundSpacesReplica,
    /// SoundSpaces' Matterport3D data (16 kHz RIRs).
    #[serde(rename = "soundspaces-mp3d")]
    SoundSpacesMp3d,
}

impl ScenePreset {
    /// The procedural family, for procedural presets.
    pub fn procedural(self) -> Option<Preset> {
        match self {
            ScenePreset::Replica => Some(Preset::Replica),
            ScenePreset::Mp3d => Some(Preset::Mp3d),
            _ => None,
        }
    }

    /// The SoundSpaces dataset, for SoundSpaces presets.
    pub fn soundspaces(self) -> Option<crate::soundspaces::Dataset> {
        match self {
            ScenePreset::SoundSpacesReplica => Some(crate::soundspaces::Dataset::Replica),
            ScenePreset::SoundSpacesMp3d => Some(crate::soundspaces::Dataset::Mp3d),
            _ => None,
        }
    }

    /// The sample rate, Hz, an env of this preset hears when the config names none: the RIR rate
    /// of SoundSpaces' data (44.1 kHz Replica, 16 kHz Matterport3D), 16 kHz for procedural scenes.
    pub fn default_sample_rate_hz(self) -> u32 {
        match self.soundspaces() {
            Some(dataset) => dataset.rir_sample_rate_hz(),
            None => 16_000,
        }
    }

    /// The name as written in configs.
    pub fn name(self) -> &'static str {
        match self {
            ScenePreset::Replica => "replica",
            ScenePreset::Mp3d => "mp3d",
            ScenePreset::SoundSpacesReplica => "soundspaces-replica",
            ScenePreset::SoundSpacesMp3d => "soundspaces-mp3d",
        }
    }
}

/// Gymnasium's autoreset modes.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum AutoresetMode {
    /// The step after an episode ends resets that env and ignores its action.
    NextStep,
    /// The step that ends an episode resets at once; the last observation goes to `final_*`.
    SameStep,
    /// No autoreset: the caller resets with a mask.
    Disabled,
}

/// One observation the agent can receive.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash, Serialize, Deserialize)]
#[serde(rename_all = "lowercase")]
pub enum Sensor {
    /// (H, W, 1) float32 in [0, 1]: z-depth in metres clipped to [0, 10], divided by 10.
    Depth,
    /// (H, W, 3) uint8.
    Rgb,
    /// (65, T, 2) float32 log-magnitude binaural spectrogram.
    Spectrogram,
    /// (2, sample_rate) float32: the binaural second the agent hears.
    Waveform,
    /// (2,) float32: distance (m) and angle (rad, positive to the left) to the goal.
    Pointgoal,
}

impl Sensor {
    /// The sensor's name as written in configs (`depth`, `rgb`, …).
    pub fn name(self) -> &'static str {
        match self {
            Sensor::Depth => "depth",
            Sensor::Rgb => "rgb",
            Sensor::Spectrogram => "spectrogram",
            Sensor::Waveform => "waveform",
            Sensor::Pointgoal => "pointgoal",
        }
    }
}
