//! The AudioGoal task (SoundSpaces 1.0 semantics): configuration, episodes, the environment state
//! machine and what it perceives, metrics, AV-WaN's maps and the waypoint step (`waypoint`), and
//! the resources the envs of a batch share (the world, the scene assets it builds, and whole-scene
//! precomputation).

pub mod assets;
pub mod benchmark;
pub mod config;
pub mod env;
pub mod env_maps;
pub mod episode;
pub mod export;
pub mod metrics;
pub mod percept;
pub mod precompute;
mod sources;
pub mod view;
pub mod waypoint;
pub mod world;

pub use assets::{GoalData, SceneAssets};
pub use benchmark::{Benchmark, TEST_EPISODE_COUNT};
pub use config::{AutoresetMode, EnvConfig, ScenePreset, Sensor, SoundSetting, Split, TaskKind};
pub use env::{Env, StepOutcome};
pub use episode::{load_dataset, parse_dataset, save_dataset, DistanceRange, Episode};
pub use metrics::EpisodeMetrics;
pub use percept::Percept;
pub use world::World;
