//! The AudioGoal task (SoundSpaces 1.0 semantics): configuration, episodes and splits, the
//! environment state machine, metrics, and the resources the envs of a batch share.

pub mod config;
pub mod env;
pub mod episode;
pub mod metrics;
pub mod shared_cache;
pub mod view;
pub mod world;

pub use config::{AutoresetMode, EnvConfig, Sensor, SoundSetting, Split, TaskKind};
pub use env::{Env, ObsSlots, StepOutcome};
pub use episode::{load_dataset, save_dataset, DistanceRange, Episode};
pub use metrics::EpisodeMetrics;
pub use world::World;
