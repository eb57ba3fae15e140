//! `BatchEnv`: N AudioGoal environments stepped in parallel with rayon, each writing into its
//! slice of preallocated structure-of-arrays buffers (EnvPool's design).
//!
//! - [`spec`]: the batch contract, one table of every field ([`FIELDS`]) and the buffers a
//!   configuration has ([`BufferSpec`]);
//! - [`buffers`]: caller-owned buffers by name, checked against the specs and cut per env;
//! - [`write`]: one writer per field;
//! - this module: the batch itself (reset, step, autoreset, scene preparation).
//!
//! The buffers belong to the caller (numpy arrays in Python, `Vec`s in tests): [`BatchEnv::buffer_specs`]
//! says what to allocate, [`Buffers::from_named`] hands them back by name. Results never depend on
//! the number of threads: envs share only caches whose values are pure functions of their keys.

pub mod buffers;
pub mod spec;
mod write;

pub use buffers::{BufferMut, Buffers, OwnedBuffers};
pub use spec::{BufferSpec, DType, Enable, Field, FieldSpec, Role, Shape, Twin, FIELDS, NUM_FIELDS};

use crate::error::{Error, Result};
use crate::nav::Action;
use crate::task::{waypoint, AutoresetMode, DistanceRange, Env, EnvConfig, StepOutcome, World};
use rayon::prelude::*;
use std::sync::Arc;
use write::write_slots;

/// The one thread that prepares scenes for batches of one (see
/// `BatchEnv::prepare_upcoming_scenes`), in a pool of its own: in the env's pool, the env's own
/// parallel work (a trace, waiting on its halves) would steal the background jobs and wait for
/// them. `None` if the thread cannot be started (the batch then prepares in the foreground).
fn background_pool() -> Option<&'static rayon::ThreadPool> {
    static POOL: std::sync::OnceLock<Option<rayon::ThreadPool>> = std::sync::OnceLock::new();
    POOL.get_or_init(|| {
        rayon::ThreadPoolBuilder::new().num_threads(1).thread_name(|_| "avsim-prepare".into()).build().ok()
    })
    .as_ref()
}

/// N environments sharing one [`World`].
pub struct BatchEnv {
    world: Arc<World>,
    envs: Vec<Env>,
    specs: Vec<BufferSpec>,
    closed: bool,
}

impl BatchEnv {
    /// `num_envs` envs running `config`; env `i` draws episodes from seed `config.seed + i`.
    pub fn new(num_envs: usize, config: EnvConfig) -> Result<BatchEnv> {
        if !(1..=4096).contains(&num_envs) {
            return Err(Error::invalid("num_envs", num_envs, "must lie in 1..=4096"));
        }
        let seed = config.seed;
        let world = Arc::new(World::new(config)?);
        let envs = (0..num_envs)
            .map(|i| Env::new(&world, i as u64, num_envs as u64, seed.wrapping_add(i as u64)))
            .collect::<Result<Vec<_>>>()?;
        let specs = spec::buffer_specs(&world.config);
        Ok(BatchEnv { world, envs, specs, closed: false })
    }

    /// Prepares (see [`World::prepare_scene`]) every scene an env's next reset may enter, one scene
    /// at a time with all threads, before the per-env parallel loop: first visits to a scene are
    /// then computed at full parallelism, and no env job blocks on another's computation.
    /// `which` selects the envs whose next episode may start in this call.
    ///
    /// A batch of one prepares in the background instead: its one env uses one thread, so waiting
    /// for the whole source pool and every frame would stall its reset for seconds; it computes
    /// what it needs on demand while a rayon job fills the caches beside it. Cached values are pure
    /// functions of their keys, so whichever computes one first, the env sees the same; an error
    /// the job meets is met again, and reported, by the env that needs the value.
    fn prepare_upcoming_scenes(&self, which: impl Fn(usize, &Env) -> bool) -> Result<()> {
        if !self.world.config.precompute {
            return Ok(());
        }
        if let ([env], Some(pool)) = (self.envs.as_slice(), background_pool()) {
            if which(0, env) {
                let scene = env.upcoming_scene(&self.world)?;
                // A job still queued when its batch is dropped is skipped.
                let world = Arc::downgrade(&self.world);
                pool.spawn(move || {
                    if let Some(world) = world.upgrade() {
                        drop(world.prepare_scene(scene));
                    }
                });
            }
            return Ok(());
        }
        let mut scenes: Vec<u32> = self
            .envs
            .iter()
            .enumerate()
            .filter(|&(i, e)| which(i, e))
            .map(|(_, e)| e.upcoming_scene(&self.world))
            .collect::<Result<Vec<_>>>()?;
        scenes.sort_unstable();
        scenes.dedup();
        scenes.into_iter().try_for_each(|s| self.world.prepare_scene(s))
    }

    /// Start–goal geodesic distances, metres, of the episodes every env generates from its next
    /// reset on (a distance curriculum); `None` restores SoundSpaces' filter.
    pub fn set_distance_range(&mut self, range: Option<DistanceRange>) {
        self.envs.iter_mut().for_each(|e| e.set_distance_range(range));
    }

    /// Number of envs.
    pub fn num_envs(&self) -> usize {
        self.envs.len()
    }

    /// The shared resources (configuration, scenes, caches).
    pub fn world(&self) -> &World {
        &self.world
    }

    /// Env `i`.
    pub fn env(&self, i: usize) -> Result<&Env> {
        self.envs
            .get(i)
            .ok_or_else(|| Error::invalid("env index", i, format!("the batch has {} envs", self.envs.len())))
    }

    /// The buffers a caller must allocate, each `num_envs × shape`.
    pub fn buffer_specs(&self) -> &[BufferSpec] {
        &self.specs
    }

    /// Closes the batch: later calls fail with [`Error::State`].
    pub fn close(&mut self) {
        self.closed = true;
    }

    fn check_open(&self) -> Result<()> {
        if self.closed {
            return Err(Error::State("the environment is closed".into()));
        }
        Ok(())
    }

    /// Resets the envs selected by `mask` (all when `None`), reseeding their episode streams
    /// with `seeds[i]` when given.
    pub fn reset(&mut self, seeds: Option<&[u64]>, mask: Option<&[bool]>, buffers: Buffers<'_>) -> Result<()> {
        self.check_open()?;
        let n = self.envs.len();
        let slots = buffers.into_env_slots(&self.specs, n)?;
        if let Some(seeds) = seeds {
            if seeds.len() != n {
                return Err(Error::invalid("seeds", seeds.len(), format!("expected {n} seeds")));
            }
        }
        if let Some(mask) = mask {
            if mask.len() != n {
                return Err(Error::invalid("reset_mask", mask.len(), format!("expected {n} entries")));
            }
        }
        if let Some(seeds) = seeds {
            for (i, env) in self.envs.iter_mut().enumerate() {
                if mask.is_none_or(|m| m[i]) {
                    env.seed(seeds[i]);
                }
            }
        }
        self.prepare_upcoming_scenes(|i, _| mask.is_none_or(|m| m[i]))?;
        let world = &*self.world;
        self.envs.par_iter_mut().zip(slots).enumerate().try_for_each(|(i, (env, mut slot))| {
            if mask.is_some_and(|m| !m[i]) {
                return Ok(());
            }
            waypoint::reset(env, world)?;
            write_slots(world, env, &StepOutcome::default(), &mut slot, Twin::Current)
        })
    }

    /// Number of actions: 4 low-level ones, or with `waypoints` the cells of the action map.
    pub fn num_actions(&self) -> usize {
        crate::task::env_maps::num_actions(&self.world.config)
    }

    /// Steps every env with `actions[i]` (0 STOP, 1 MOVE_FORWARD, 2 TURN_LEFT, 3 TURN_RIGHT; with
    /// `waypoints`, a cell of the 9 × 9 action map, 40 = STOP, walked to in low-level steps by the
    /// planner: `task::waypoint`), autoresetting as configured. Nothing moves unless every action
    /// is valid.
    pub fn step(&mut self, actions: &[i64], buffers: Buffers<'_>) -> Result<()> {
        self.check_open()?;
        let n = self.envs.len();
        let slots = buffers.into_env_slots(&self.specs, n)?;
        if actions.len() != n {
            return Err(Error::invalid(
                "actions",
                format!("{} actions", actions.len()),
                format!("expected {n}, one per env"),
            ));
        }
        let num_actions = self.num_actions();
        if let Some((i, &a)) = actions.iter().enumerate().find(|(_, &a)| !(0..num_actions as i64).contains(&a)) {
            let valid = if self.world.config.waypoints {
                format!("a cell of the action map, 0..{num_actions} ({} = STOP)", crate::maps::STOP_CELL)
            } else {
                Action::numbering()
            };
            return Err(Error::invalid("actions", format!("[{i}] = {a}"), format!("expected {valid}")));
        }
        let mode = self.world.config.autoreset_mode;
        if let Some(i) = self.envs.iter().position(|e| e.episode().is_none()) {
            return Err(Error::State(format!("env {i} has not been reset; call reset() first")));
        }
        if mode == AutoresetMode::Disabled {
            if let Some(i) = self.envs.iter().position(Env::is_done) {
                return Err(Error::State(format!(
                    "env {i}'s episode has ended and autoreset is disabled: reset it with reset_mask first"
                )));
            }
        }
        // NEXT_STEP resets the envs that are done; SAME_STEP may reset any env whose step ends it.
        match mode {
            AutoresetMode::NextStep => self.prepare_upcoming_scenes(|_, e| e.is_done())?,
            AutoresetMode::SameStep => self.prepare_upcoming_scenes(|_, _| true)?,
            AutoresetMode::Disabled => {}
        }
        let world = &*self.world;
        self.envs.par_iter_mut().zip(slots).zip(actions).try_for_each(|((env, mut slot), &action)| {
            if mode == AutoresetMode::NextStep && env.is_done() {
                waypoint::reset(env, world)?;
                return write_slots(world, env, &StepOutcome::default(), &mut slot, Twin::Current);
            }
            let outcome = waypoint::act(env, world, action)?;
            if mode == AutoresetMode::SameStep && outcome.metrics.is_some() {
                // The last state of the finished episode goes to the `final_` twins; the current
                // slots then describe the first state of the next episode.
                write_slots(world, env, &outcome, &mut slot, Twin::Final)?;
                waypoint::reset(env, world)?;
            }
            write_slots(world, env, &outcome, &mut slot, Twin::Current)
        })
    }
}
