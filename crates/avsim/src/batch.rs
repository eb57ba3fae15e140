//! `BatchEnv`: N AudioGoal environments stepped in parallel with rayon, each writing into its
//! slice of preallocated structure-of-arrays buffers (EnvPool's design).
//!
//! The buffers belong to the caller (numpy arrays in Python, `Vec`s in tests): [`BatchEnv::buffer_specs`]
//! says what to allocate, [`Buffers::from_named`] hands them back by name. Results never depend on
//! the number of threads: envs share only caches whose values are pure functions of their keys.

use crate::error::{Error, Result};
use crate::nav::Action;
use crate::task::{AutoresetMode, DistanceRange, EnvConfig, EpisodeMetrics, Sensor, World};
use crate::task::{Env, ObsSlots, StepOutcome};
use rayon::prelude::*;
use std::collections::HashMap;
use std::sync::Arc;

/// Element type of a buffer.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum DType {
    /// `float32`.
    F32,
    /// `uint8`.
    U8,
    /// `bool`.
    Bool,
    /// `int64`.
    I64,
}

impl DType {
    /// numpy's name of the type.
    pub fn numpy_name(self) -> &'static str {
        match self {
            DType::F32 => "float32",
            DType::U8 => "uint8",
            DType::Bool => "bool",
            DType::I64 => "int64",
        }
    }
}

/// One buffer the caller allocates: `num_envs × shape` elements of `dtype`.
#[derive(Clone, Debug, PartialEq)]
pub struct BufferSpec {
    /// Name (`depth`, `reward`, `episode_spl`, `final_depth`, …).
    pub name: String,
    /// Shape of one env's part.
    pub shape: Vec<usize>,
    /// Element type.
    pub dtype: DType,
    /// Whether it is an observation (part of the observation space).
    pub observation: bool,
    /// Lower bound of observation values.
    pub low: f64,
    /// Upper bound of observation values.
    pub high: f64,
}

impl BufferSpec {
    fn new(name: &str, shape: &[usize], dtype: DType) -> Self {
        BufferSpec { name: name.into(), shape: shape.to_vec(), dtype, observation: false, low: 0.0, high: 0.0 }
    }

    fn observation(name: &str, shape: &[usize], dtype: DType, low: f64, high: f64) -> Self {
        BufferSpec { name: name.into(), shape: shape.to_vec(), dtype, observation: true, low, high }
    }

    /// Elements per env.
    pub fn len_per_env(&self) -> usize {
        self.shape.iter().product()
    }
}

/// A mutable view of one caller-owned buffer.
pub enum BufferMut<'a> {
    /// `float32` data.
    F32(&'a mut [f32]),
    /// `uint8` data.
    U8(&'a mut [u8]),
    /// `bool` data.
    Bool(&'a mut [bool]),
    /// `int64` data.
    I64(&'a mut [i64]),
}

/// The observation buffers of the batch (each `None` when its sensor is off).
#[derive(Default)]
pub struct ObsBuffers<'a> {
    depth: Option<&'a mut [f32]>,
    rgb: Option<&'a mut [u8]>,
    spectrogram: Option<&'a mut [f32]>,
    waveform: Option<&'a mut [f32]>,
    pointgoal: Option<&'a mut [f32]>,
}

/// Per-episode statistics written when an episode ends (`done` is the mask).
struct EpisodeBuffers<'a> {
    done: &'a mut [bool],
    r: &'a mut [f32],
    l: &'a mut [i64],
    success: &'a mut [bool],
    spl: &'a mut [f32],
    sna: &'a mut [f32],
    distance_to_goal: &'a mut [f32],
    num_actions: &'a mut [i64],
    collisions: &'a mut [i64],
}

/// Every buffer of a batch, borrowed from the caller for one call.
pub struct Buffers<'a> {
    obs: ObsBuffers<'a>,
    final_obs: ObsBuffers<'a>,
    reward: &'a mut [f32],
    terminated: &'a mut [bool],
    truncated: &'a mut [bool],
    distance_to_goal: &'a mut [f32],
    final_distance_to_goal: Option<&'a mut [f32]>,
    oracle_action: Option<&'a mut [i64]>,
    final_oracle_action: Option<&'a mut [i64]>,
    goal_vector: Option<&'a mut [f32]>,
    final_goal_vector: Option<&'a mut [f32]>,
    node: &'a mut [i64],
    heading: &'a mut [i64],
    episode: EpisodeBuffers<'a>,
}

macro_rules! take {
    ($map:expr, $name:expr, $variant:ident) => {
        match $map.remove($name) {
            Some(BufferMut::$variant(s)) => Some(s),
            Some(_) => return Err(Error::invalid("buffer", $name, "has the wrong dtype")),
            None => None,
        }
    };
}

fn required<T>(buffer: Option<T>, name: &str) -> Result<T> {
    buffer.ok_or_else(|| Error::invalid("buffer", name, "is missing"))
}

impl<'a> Buffers<'a> {
    /// Collects buffers by name (see [`BatchEnv::buffer_specs`]); lengths are checked by the batch.
    pub fn from_named(mut named: HashMap<String, BufferMut<'a>>) -> Result<Buffers<'a>> {
        let obs = |named: &mut HashMap<String, BufferMut<'a>>, prefix: &str| -> Result<ObsBuffers<'a>> {
            Ok(ObsBuffers {
                depth: take!(named, &format!("{prefix}depth"), F32),
                rgb: take!(named, &format!("{prefix}rgb"), U8),
                spectrogram: take!(named, &format!("{prefix}spectrogram"), F32),
                waveform: take!(named, &format!("{prefix}waveform"), F32),
                pointgoal: take!(named, &format!("{prefix}pointgoal"), F32),
            })
        };
        let main = obs(&mut named, "")?;
        let final_obs = obs(&mut named, "final_")?;
        let episode = EpisodeBuffers {
            done: required(take!(named, "episode_done", Bool), "episode_done")?,
            r: required(take!(named, "episode_r", F32), "episode_r")?,
            l: required(take!(named, "episode_l", I64), "episode_l")?,
            success: required(take!(named, "episode_success", Bool), "episode_success")?,
            spl: required(take!(named, "episode_spl", F32), "episode_spl")?,
            sna: required(take!(named, "episode_sna", F32), "episode_sna")?,
            distance_to_goal: required(take!(named, "episode_distance_to_goal", F32), "episode_distance_to_goal")?,
            num_actions: required(take!(named, "episode_num_actions", I64), "episode_num_actions")?,
            collisions: required(take!(named, "episode_collisions", I64), "episode_collisions")?,
        };
        let buffers = Buffers {
            obs: main,
            final_obs,
            reward: required(take!(named, "reward", F32), "reward")?,
            terminated: required(take!(named, "terminated", Bool), "terminated")?,
            truncated: required(take!(named, "truncated", Bool), "truncated")?,
            distance_to_goal: required(take!(named, "distance_to_goal", F32), "distance_to_goal")?,
            final_distance_to_goal: take!(named, "final_distance_to_goal", F32),
            oracle_action: take!(named, "oracle_action", I64),
            final_oracle_action: take!(named, "final_oracle_action", I64),
            goal_vector: take!(named, "goal_vector", F32),
            final_goal_vector: take!(named, "final_goal_vector", F32),
            node: required(take!(named, "node", I64), "node")?,
            heading: required(take!(named, "heading", I64), "heading")?,
            episode,
        };
        if let Some(name) = named.keys().next() {
            return Err(Error::invalid("buffer", name, "is not a buffer of BatchEnv"));
        }
        Ok(buffers)
    }
}

/// One env's slice of every buffer.
struct EnvSlots<'a> {
    obs: ObsSlots<'a>,
    final_obs: ObsSlots<'a>,
    reward: &'a mut f32,
    terminated: &'a mut bool,
    truncated: &'a mut bool,
    distance_to_goal: &'a mut f32,
    final_distance_to_goal: Option<&'a mut f32>,
    oracle_action: Option<&'a mut i64>,
    final_oracle_action: Option<&'a mut i64>,
    goal_vector: Option<&'a mut [f32]>,
    final_goal_vector: Option<&'a mut [f32]>,
    node: &'a mut i64,
    heading: &'a mut i64,
    episode_done: &'a mut bool,
    episode: [&'a mut f32; 4],
    episode_ints: [&'a mut i64; 3],
    episode_success: &'a mut bool,
}

fn chunks<T>(slice: Option<&mut [T]>, n: usize) -> Vec<Option<&mut [T]>> {
    match slice {
        Some(s) if n > 0 => s.chunks_mut(s.len() / n).map(Some).collect(),
        _ => (0..n).map(|_| None).collect(),
    }
}

fn obs_slots<'a>(obs: ObsBuffers<'a>, n: usize) -> Vec<ObsSlots<'a>> {
    let mut depth = chunks(obs.depth, n).into_iter();
    let mut rgb = chunks(obs.rgb, n).into_iter();
    let mut spectrogram = chunks(obs.spectrogram, n).into_iter();
    let mut waveform = chunks(obs.waveform, n).into_iter();
    let mut pointgoal = chunks(obs.pointgoal, n).into_iter();
    (0..n)
        .map(|_| ObsSlots {
            depth: depth.next().flatten(),
            rgb: rgb.next().flatten(),
            spectrogram: spectrogram.next().flatten(),
            waveform: waveform.next().flatten(),
            pointgoal: pointgoal.next().flatten(),
        })
        .collect()
}

fn env_slots(b: Buffers<'_>, n: usize) -> Vec<EnvSlots<'_>> {
    let mut obs = obs_slots(b.obs, n).into_iter();
    let mut final_obs = obs_slots(b.final_obs, n).into_iter();
    let mut final_distance = chunks(b.final_distance_to_goal, n).into_iter();
    let mut oracle = chunks(b.oracle_action, n).into_iter();
    let mut final_oracle = chunks(b.final_oracle_action, n).into_iter();
    let mut goal_vector = chunks(b.goal_vector, n).into_iter();
    let mut final_goal_vector = chunks(b.final_goal_vector, n).into_iter();
    let e = b.episode;
    let mut reward = b.reward.iter_mut();
    let mut terminated = b.terminated.iter_mut();
    let mut truncated = b.truncated.iter_mut();
    let mut distance = b.distance_to_goal.iter_mut();
    let mut node = b.node.iter_mut();
    let mut heading = b.heading.iter_mut();
    let mut done = e.done.iter_mut();
    let mut success = e.success.iter_mut();
    let mut r = e.r.iter_mut();
    let mut spl = e.spl.iter_mut();
    let mut sna = e.sna.iter_mut();
    let mut end_distance = e.distance_to_goal.iter_mut();
    let mut length = e.l.iter_mut();
    let mut actions = e.num_actions.iter_mut();
    let mut collisions = e.collisions.iter_mut();
    let mut slots = Vec::with_capacity(n);
    // Lengths were checked against the specs, so every iterator yields `n` items.
    while let (Some(reward), Some(terminated), Some(truncated), Some(distance), Some(node), Some(heading)) =
        (reward.next(), terminated.next(), truncated.next(), distance.next(), node.next(), heading.next())
    {
        let (Some(done), Some(success), Some(r), Some(spl), Some(sna), Some(end_distance)) =
            (done.next(), success.next(), r.next(), spl.next(), sna.next(), end_distance.next())
        else {
            break;
        };
        let (Some(length), Some(actions), Some(collisions)) = (length.next(), actions.next(), collisions.next()) else {
            break;
        };
        slots.push(EnvSlots {
            obs: obs.next().unwrap_or_default(),
            final_obs: final_obs.next().unwrap_or_default(),
            reward,
            terminated,
            truncated,
            distance_to_goal: distance,
            final_distance_to_goal: final_distance.next().flatten().and_then(|s| s.first_mut()),
            oracle_action: oracle.next().flatten().and_then(|s| s.first_mut()),
            final_oracle_action: final_oracle.next().flatten().and_then(|s| s.first_mut()),
            goal_vector: goal_vector.next().flatten(),
            final_goal_vector: final_goal_vector.next().flatten(),
            node,
            heading,
            episode_done: done,
            episode: [r, spl, sna, end_distance],
            episode_ints: [length, actions, collisions],
            episode_success: success,
        });
    }
    slots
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
        let specs = buffer_specs(&world);
        Ok(BatchEnv { world, envs, specs, closed: false })
    }

    /// Prepares (see [`World::prepare_scene`]) every scene an env's next reset may enter, one scene
    /// at a time with all threads, before the per-env parallel loop: first visits to a scene are
    /// then computed at full parallelism, and no env job blocks on another's computation.
    /// `which` selects the envs whose next episode may start in this call.
    fn prepare_upcoming_scenes(&self, which: impl Fn(usize, &Env) -> bool) -> Result<()> {
        if !self.world.config.precompute {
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

    fn check_lengths(&self, buffers: &Buffers<'_>) -> Result<()> {
        let n = self.envs.len();
        let want = |name: &str| self.specs.iter().find(|s| s.name == name).map(|s| s.len_per_env() * n);
        let check = |name: &str, len: Option<usize>| -> Result<()> {
            match (want(name), len) {
                (Some(w), Some(l)) if w != l => {
                    Err(Error::invalid("buffer", name, format!("has {l} elements, expected {w}")))
                }
                (Some(_), None) => Err(Error::invalid("buffer", name, "is missing")),
                (None, Some(_)) => Err(Error::invalid("buffer", name, "is not used by this configuration")),
                _ => Ok(()),
            }
        };
        for (prefix, obs) in [("", &buffers.obs), ("final_", &buffers.final_obs)] {
            check(&format!("{prefix}depth"), obs.depth.as_ref().map(|s| s.len()))?;
            check(&format!("{prefix}rgb"), obs.rgb.as_ref().map(|s| s.len()))?;
            check(&format!("{prefix}spectrogram"), obs.spectrogram.as_ref().map(|s| s.len()))?;
            check(&format!("{prefix}waveform"), obs.waveform.as_ref().map(|s| s.len()))?;
            check(&format!("{prefix}pointgoal"), obs.pointgoal.as_ref().map(|s| s.len()))?;
        }
        check("final_distance_to_goal", buffers.final_distance_to_goal.as_ref().map(|s| s.len()))?;
        check("oracle_action", buffers.oracle_action.as_ref().map(|s| s.len()))?;
        check("final_oracle_action", buffers.final_oracle_action.as_ref().map(|s| s.len()))?;
        check("goal_vector", buffers.goal_vector.as_ref().map(|s| s.len()))?;
        check("final_goal_vector", buffers.final_goal_vector.as_ref().map(|s| s.len()))?;
        let e = &buffers.episode;
        for (name, len) in [
            ("reward", buffers.reward.len()),
            ("terminated", buffers.terminated.len()),
            ("truncated", buffers.truncated.len()),
            ("distance_to_goal", buffers.distance_to_goal.len()),
            ("node", buffers.node.len()),
            ("heading", buffers.heading.len()),
            ("episode_done", e.done.len()),
            ("episode_r", e.r.len()),
            ("episode_l", e.l.len()),
            ("episode_success", e.success.len()),
            ("episode_spl", e.spl.len()),
            ("episode_sna", e.sna.len()),
            ("episode_distance_to_goal", e.distance_to_goal.len()),
            ("episode_num_actions", e.num_actions.len()),
            ("episode_collisions", e.collisions.len()),
        ] {
            check(name, Some(len))?;
        }
        Ok(())
    }

    /// Resets the envs selected by `mask` (all when `None`), reseeding their episode streams
    /// with `seeds[i]` when given.
    pub fn reset(&mut self, seeds: Option<&[u64]>, mask: Option<&[bool]>, buffers: Buffers<'_>) -> Result<()> {
        self.check_open()?;
        self.check_lengths(&buffers)?;
        let n = self.envs.len();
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
        let slots = env_slots(buffers, n);
        self.envs.par_iter_mut().zip(slots).enumerate().try_for_each(|(i, (env, mut slot))| {
            if mask.is_some_and(|m| !m[i]) {
                return Ok(());
            }
            env.reset(world)?;
            write_fresh(world, env, &mut slot)
        })
    }

    /// Steps every env with `actions[i]` (0 STOP, 1 MOVE_FORWARD, 2 TURN_LEFT, 3 TURN_RIGHT),
    /// autoresetting as configured. Nothing moves unless every action is valid.
    pub fn step(&mut self, actions: &[i64], buffers: Buffers<'_>) -> Result<()> {
        self.check_open()?;
        self.check_lengths(&buffers)?;
        let n = self.envs.len();
        if actions.len() != n {
            return Err(Error::invalid(
                "actions",
                format!("{} actions", actions.len()),
                format!("expected {n}, one per env"),
            ));
        }
        let actions: Vec<Action> = actions
            .iter()
            .enumerate()
            .map(|(i, &a)| {
                Action::try_from(a).map_err(|_| {
                    Error::invalid(
                        "actions",
                        format!("[{i}] = {a}"),
                        "expected 0 STOP, 1 MOVE_FORWARD, 2 TURN_LEFT, 3 TURN_RIGHT",
                    )
                })
            })
            .collect::<Result<_>>()?;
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
        let slots = env_slots(buffers, n);
        self.envs.par_iter_mut().zip(slots).zip(actions).try_for_each(|((env, mut slot), action)| {
            if mode == AutoresetMode::NextStep && env.is_done() {
                env.reset(world)?;
                return write_fresh(world, env, &mut slot);
            }
            let outcome = env.step(world, action)?;
            let ended = outcome.metrics.is_some();
            if mode == AutoresetMode::SameStep && ended {
                env.observe(world, &mut slot.final_obs)?;
                if let Some(d) = slot.final_distance_to_goal.as_deref_mut() {
                    *d = env.distance_to_goal();
                }
                if let Some(a) = slot.final_oracle_action.as_deref_mut() {
                    *a = env.oracle_action() as i64;
                }
                if let Some(g) = slot.final_goal_vector.as_deref_mut() {
                    g.copy_from_slice(&env.goal_vector()?);
                }
                write_outcome(&outcome, &mut slot);
                env.reset(world)?;
                env.observe(world, &mut slot.obs)?;
                return write_state(env, &mut slot);
            }
            env.observe(world, &mut slot.obs)?;
            write_outcome(&outcome, &mut slot);
            write_state(env, &mut slot)
        })
    }
}

/// Observation and state of a freshly reset env; reward 0, not done.
fn write_fresh(world: &World, env: &mut Env, slot: &mut EnvSlots<'_>) -> Result<()> {
    env.observe(world, &mut slot.obs)?;
    write_outcome(&StepOutcome::default(), slot);
    write_state(env, slot)
}

fn write_outcome(outcome: &StepOutcome, slot: &mut EnvSlots<'_>) {
    *slot.reward = outcome.reward;
    *slot.terminated = outcome.terminated;
    *slot.truncated = outcome.truncated;
    *slot.episode_done = outcome.metrics.is_some();
    let m = outcome.metrics.unwrap_or_default();
    let EpisodeMetrics { success, spl, sna, distance_to_goal, num_actions, collisions, episode_return, episode_length } =
        m;
    let [r, s, a, d] = &mut slot.episode;
    (**r, **s, **a, **d) = (episode_return, spl, sna, distance_to_goal);
    let [l, actions, c] = &mut slot.episode_ints;
    (**l, **actions, **c) = (episode_length as i64, num_actions as i64, collisions as i64);
    *slot.episode_success = success;
}

fn write_state(env: &Env, slot: &mut EnvSlots<'_>) -> Result<()> {
    let (node, heading) = env.pose();
    *slot.node = node as i64;
    *slot.heading = heading.index() as i64;
    *slot.distance_to_goal = env.distance_to_goal();
    if let Some(a) = slot.oracle_action.as_deref_mut() {
        *a = env.oracle_action() as i64;
    }
    if let Some(g) = slot.goal_vector.as_deref_mut() {
        g.copy_from_slice(&env.goal_vector()?);
    }
    Ok(())
}

fn buffer_specs(world: &World) -> Vec<BufferSpec> {
    let c = &world.config;
    let (h, w) = (c.height as usize, c.width as usize);
    let sr = c.sample_rate as usize;
    let frames = sr.div_ceil(160) + usize::from(sr % 160 == 0);
    let spectrogram_t = frames.div_ceil(4);
    let mut observations = Vec::new();
    for sensor in &world.sensors {
        observations.push(match sensor {
            Sensor::Depth => BufferSpec::observation("depth", &[h, w, 1], DType::F32, 0.0, 1.0),
            Sensor::Rgb => BufferSpec::observation("rgb", &[h, w, 3], DType::U8, 0.0, 255.0),
            Sensor::Spectrogram => {
                BufferSpec::observation("spectrogram", &[65, spectrogram_t, 2], DType::F32, 0.0, f32::MAX as f64)
            }
            Sensor::Waveform => {
                BufferSpec::observation("waveform", &[2, sr], DType::F32, -f32::MAX as f64, f32::MAX as f64)
            }
            Sensor::Pointgoal => {
                BufferSpec::observation("pointgoal", &[2], DType::F32, -f32::MAX as f64, f32::MAX as f64)
            }
        });
    }
    let mut specs = observations.clone();
    let same_step = c.autoreset_mode == AutoresetMode::SameStep;
    if same_step {
        specs.extend(observations.iter().map(|o| BufferSpec {
            name: format!("final_{}", o.name),
            observation: false,
            ..o.clone()
        }));
        specs.push(BufferSpec::new("final_distance_to_goal", &[], DType::F32));
    }
    specs.extend([
        BufferSpec::new("reward", &[], DType::F32),
        BufferSpec::new("terminated", &[], DType::Bool),
        BufferSpec::new("truncated", &[], DType::Bool),
        BufferSpec::new("distance_to_goal", &[], DType::F32),
        BufferSpec::new("node", &[], DType::I64),
        BufferSpec::new("heading", &[], DType::I64),
        BufferSpec::new("episode_done", &[], DType::Bool),
        BufferSpec::new("episode_r", &[], DType::F32),
        BufferSpec::new("episode_l", &[], DType::I64),
        BufferSpec::new("episode_success", &[], DType::Bool),
        BufferSpec::new("episode_spl", &[], DType::F32),
        BufferSpec::new("episode_sna", &[], DType::F32),
        BufferSpec::new("episode_distance_to_goal", &[], DType::F32),
        BufferSpec::new("episode_num_actions", &[], DType::I64),
        BufferSpec::new("episode_collisions", &[], DType::I64),
    ]);
    if c.oracle_actions {
        specs.push(BufferSpec::new("oracle_action", &[], DType::I64));
        if same_step {
            specs.push(BufferSpec::new("final_oracle_action", &[], DType::I64));
        }
    }
    if c.goal_info {
        specs.push(BufferSpec::new("goal_vector", &[2], DType::F32));
        if same_step {
            specs.push(BufferSpec::new("final_goal_vector", &[2], DType::F32));
        }
    }
    specs
}

/// Caller-side storage for tests and Rust users: one `Vec` per buffer spec.
pub struct OwnedBuffers {
    /// The buffers, by name.
    pub f32s: HashMap<String, Vec<f32>>,
    /// `uint8` buffers.
    pub u8s: HashMap<String, Vec<u8>>,
    /// `bool` buffers.
    pub bools: HashMap<String, Vec<bool>>,
    /// `int64` buffers.
    pub i64s: HashMap<String, Vec<i64>>,
}

impl OwnedBuffers {
    /// Allocates every buffer of `batch`.
    pub fn new(batch: &BatchEnv) -> OwnedBuffers {
        let n = batch.num_envs();
        let mut owned =
            OwnedBuffers { f32s: HashMap::new(), u8s: HashMap::new(), bools: HashMap::new(), i64s: HashMap::new() };
        for spec in batch.buffer_specs() {
            let len = spec.len_per_env() * n;
            match spec.dtype {
                DType::F32 => drop(owned.f32s.insert(spec.name.clone(), vec![0.0; len])),
                DType::U8 => drop(owned.u8s.insert(spec.name.clone(), vec![0; len])),
                DType::Bool => drop(owned.bools.insert(spec.name.clone(), vec![false; len])),
                DType::I64 => drop(owned.i64s.insert(spec.name.clone(), vec![0; len])),
            }
        }
        owned
    }

    /// Borrows everything for one call.
    pub fn buffers(&mut self) -> Result<Buffers<'_>> {
        let mut named: HashMap<String, BufferMut<'_>> = HashMap::new();
        named.extend(self.f32s.iter_mut().map(|(k, v)| (k.clone(), BufferMut::F32(v.as_mut_slice()))));
        named.extend(self.u8s.iter_mut().map(|(k, v)| (k.clone(), BufferMut::U8(v.as_mut_slice()))));
        named.extend(self.bools.iter_mut().map(|(k, v)| (k.clone(), BufferMut::Bool(v.as_mut_slice()))));
        named.extend(self.i64s.iter_mut().map(|(k, v)| (k.clone(), BufferMut::I64(v.as_mut_slice()))));
        Buffers::from_named(named)
    }
}
