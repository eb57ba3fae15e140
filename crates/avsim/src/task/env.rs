//! One AudioGoal environment: episode state, transitions, reward and metrics. It owns no shared
//! data: scenes and caches come from the [`World`]. What it perceives is read through a
//! [`Percept`](super::percept::Percept).

use super::assets::{GoalData, SceneAssets};
use super::env_maps::EnvMaps;
use super::episode::{draw_until_hosted, sample_episode, sample_episode_in_range, DistanceRange, Episode, EpisodeDraw};
use super::metrics::{sna, spl, EpisodeMetrics};
use super::world::World;
use crate::audio::{SoundColour, Spectrogram, StepConvolver};
use crate::error::{Error, Result};
use crate::nav::{Action, Heading};
use crate::seed;
use rand::{RngExt, SeedableRng};
use rand_chacha::ChaCha8Rng;
use realfft::num_complex::Complex;
use std::sync::Arc;

/// Per-step reward for time (SoundSpaces' slack reward).
pub const SLACK_REWARD: f32 = -0.01;
/// Reward for calling STOP on the goal.
pub const SUCCESS_REWARD: f32 = 10.0;
/// Depth beyond this many metres reads as 1.0.
pub const MAX_DEPTH_M: f32 = 10.0;

/// What a step did.
#[derive(Clone, Copy, Debug, Default, PartialEq)]
pub struct StepOutcome {
    /// Reward of the step.
    pub reward: f32,
    /// STOP was called.
    pub terminated: bool,
    /// The step limit was reached without STOP.
    pub truncated: bool,
    /// The forward move was blocked.
    pub collided: bool,
    /// Set when the episode ended with this step.
    pub metrics: Option<EpisodeMetrics>,
}

/// One environment.
pub struct Env {
    stream_seed: u64,
    episodes_started: u64,
    /// Index of this env in its batch (dataset episodes are dealt round robin).
    env_index: u64,
    num_envs: u64,
    pub(super) episode: Option<Episode>,
    pub(super) assets: Option<Arc<SceneAssets>>,
    pub(super) goal: Option<Arc<GoalData>>,
    pub(super) sound: u32,
    pub(super) node: u32,
    pub(super) heading: Heading,
    pub(super) steps: u32,
    walked_m: f32,
    collisions: u32,
    episode_return: f32,
    done: bool,
    pub(super) convolver: StepConvolver,
    pub(super) spectrogram: Spectrogram,
    /// The binaural second last heard, left and right ear (see [`super::percept::Percept`]).
    pub(super) left: Vec<f32>,
    pub(super) right: Vec<f32>,
    /// Whether `left` and `right` hold the current state's second.
    pub(super) heard: bool,
    /// This episode's sound colour (`augment_*` keys; the default leaves the sound as it is).
    colour: SoundColour,
    /// Its gain per bin of the convolver's FFT, empty when the colour changes nothing.
    pub(super) colour_gains: Vec<Complex<f32>>,
    /// AV-WaN's maps and planner, when the configuration turns them on.
    pub(super) maps: Option<Box<EnvMaps>>,
    trajectory: Vec<(u32, u8)>,
    distance_range: Option<DistanceRange>,
}

impl Env {
    /// A fresh env drawing episodes from the stream of `stream_seed`.
    pub fn new(world: &World, env_index: u64, num_envs: u64, stream_seed: u64) -> Result<Env> {
        let sr = world.config.sample_rate;
        let convolver = world.convolver(world.rir_len())?;
        let spectrogram = Spectrogram::new(sr, sr as usize)?;
        Ok(Env {
            stream_seed,
            episodes_started: 0,
            env_index,
            num_envs,
            episode: None,
            assets: None,
            goal: None,
            sound: 0,
            node: 0,
            heading: Heading::new(0)?,
            steps: 0,
            walked_m: 0.0,
            collisions: 0,
            episode_return: 0.0,
            done: true,
            convolver,
            spectrogram,
            left: vec![0.0; sr as usize],
            right: vec![0.0; sr as usize],
            heard: false,
            colour: SoundColour::default(),
            colour_gains: Vec::new(),
            maps: EnvMaps::for_config(&world.config, &world.camera)?,
            trajectory: Vec::new(),
            distance_range: None,
        })
    }

    /// The seed of this env's episode stream.
    pub fn stream_seed(&self) -> u64 {
        self.stream_seed
    }

    /// Episodes started since the stream was (re)seeded.
    pub fn episodes_started(&self) -> u64 {
        self.episodes_started
    }

    /// Restarts the episode stream from `seed`.
    pub fn seed(&mut self, seed: u64) {
        self.stream_seed = seed;
        self.episodes_started = 0;
    }

    /// Start–goal distances of the episodes generated from the next reset on (a curriculum);
    /// `None` restores SoundSpaces' filter. Dataset episodes are replayed as stored.
    pub fn set_distance_range(&mut self, range: Option<DistanceRange>) {
        self.distance_range = range;
    }

    /// Whether the current episode has ended (or none has started).
    pub fn is_done(&self) -> bool {
        self.done
    }

    /// The current episode.
    pub fn episode(&self) -> Option<&Episode> {
        self.episode.as_ref()
    }

    /// The scene of the current episode.
    pub fn assets(&self) -> Option<&Arc<SceneAssets>> {
        self.assets.as_ref()
    }

    /// (node, heading) visited so far this episode, the start first.
    pub fn trajectory(&self) -> &[(u32, u8)] {
        &self.trajectory
    }

    /// Current node and heading.
    pub fn pose(&self) -> (u32, Heading) {
        (self.node, self.heading)
    }

    /// The agent's maps (`maps` or `waypoints` on, after a reset).
    pub fn maps(&self) -> Option<&crate::maps::AgentMaps> {
        self.maps.as_deref().map(|m| &m.maps)
    }

    /// The colour (level, tilt, low-pass) the current episode hears its sound in.
    pub fn colour(&self) -> SoundColour {
        self.colour
    }

    /// Actions taken in the current episode.
    pub fn steps(&self) -> u32 {
        self.steps
    }

    /// The first draw of episode `k` of the stream, which both [`Env::upcoming_scene`] and
    /// [`Env::reset`] make: the dataset's episode, or the episode RNG with the scene it chose.
    fn draw<'w>(&self, world: &'w World, k: u64) -> Result<Draw<'w>> {
        match &world.dataset {
            Some(episodes) => {
                // Dataset episodes are dealt round robin over the envs of the batch.
                let i = ((self.env_index + k * self.num_envs) % episodes.len().max(1) as u64) as usize;
                let episode = episodes.get(i).ok_or_else(|| Error::invalid("dataset", "[]", "holds no episode"))?;
                Ok(Draw::Dataset(episode))
            }
            None => {
                let mut rng = ChaCha8Rng::seed_from_u64(seed::mix(self.stream_seed, k, seed::EPISODES));
                let scene = rng.random_range(0..world.num_scenes() as u32);
                Ok(Draw::Generated { rng, scene })
            }
        }
    }

    /// Index of the scene the next [`Env::reset`] will start an episode in, without starting it
    /// (the batch uses it to prepare scenes before stepping in parallel).
    pub fn upcoming_scene(&self, world: &World) -> Result<u32> {
        match self.draw(world, self.episodes_started)? {
            Draw::Dataset(episode) => world.scene_index(&episode.scene),
            Draw::Generated { scene, .. } => Ok(scene),
        }
    }

    /// Starts the next episode of the stream.
    pub fn reset(&mut self, world: &World) -> Result<()> {
        let k = self.episodes_started;
        self.episodes_started += 1;
        let episode = match self.draw(world, k)? {
            Draw::Dataset(episode) => episode.clone(),
            Draw::Generated { mut rng, scene } => {
                let scene = world.scene(scene)?;
                let sound = &world.sound_names[rng.random_range(0..world.sound_names.len())];
                draw_episode(world, &scene, k, sound, self.distance_range, &mut rng)?
            }
        };
        let assets = world.scene(world.scene_index(&episode.scene)?)?;
        let n = assets.nav.num_nodes() as u32;
        for (name, node) in [("start_node", episode.start_node), ("goal_node", episode.goal_node)] {
            if node >= n {
                return Err(Error::invalid(name, node, format!("scene '{}' has {n} nodes", episode.scene)));
            }
        }
        let goal = world.goal(&assets, episode.goal_node)?;
        if self.convolver.rir_len() != goal.rir_len {
            self.convolver = world.convolver(goal.rir_len)?;
        }
        if !goal.distances[episode.start_node as usize].is_finite() {
            return Err(Error::invalid(
                "goal_node",
                episode.goal_node,
                format!("unreachable from start node {} in '{}'", episode.start_node, episode.scene),
            ));
        }
        let jitter = world.config.colour_jitter()?;
        self.colour = jitter.draw(&mut ChaCha8Rng::seed_from_u64(seed::mix(self.stream_seed, k, seed::SOUND_COLOUR)));
        self.colour_gains = if jitter.is_off() {
            Vec::new()
        } else {
            self.colour.bin_gains(world.config.sample_rate, self.convolver.fft_len())
        };
        self.sound = world.sound_index(&episode.sound)?;
        self.node = episode.start_node;
        self.heading = Heading::new(episode.start_heading)?;
        self.steps = 0;
        self.walked_m = 0.0;
        self.collisions = 0;
        self.episode_return = 0.0;
        self.done = false;
        self.trajectory.clear();
        self.trajectory.push((self.node, self.heading.index() as u8));
        self.episode = Some(episode);
        self.assets = Some(assets);
        self.goal = Some(goal);
        self.heard = false;
        Ok(())
    }

    /// Applies `action`. The episode must be running.
    pub fn step(&mut self, world: &World, action: Action) -> Result<StepOutcome> {
        let (Some(assets), Some(goal), Some(episode)) = (&self.assets, &self.goal, &self.episode) else {
            return Err(Error::State("step before reset".into()));
        };
        if self.done {
            return Err(Error::State("step after the episode ended; reset first".into()));
        }
        let before = goal.distances[self.node as usize];
        let mut collided = false;
        match action {
            Action::Stop => {}
            Action::MoveForward => match assets.nav.neighbor(self.node, self.heading) {
                Some(next) => {
                    self.node = next;
                    self.walked_m += assets.nav.spacing_m();
                }
                None => {
                    collided = true;
                    self.collisions += 1;
                }
            },
            Action::TurnLeft => self.heading = self.heading.turn_left(),
            Action::TurnRight => self.heading = self.heading.turn_right(),
        }
        self.steps += 1;
        self.heard = false;
        self.trajectory.push((self.node, self.heading.index() as u8));
        let after = goal.distances[self.node as usize];
        let terminated = action == Action::Stop;
        let success = terminated && self.goal_reached(world.config.success_distance_m);
        let mut reward = SLACK_REWARD + world.config.distance_reward_scale * (before - after);
        if success {
            reward += SUCCESS_REWARD;
        }
        self.episode_return += reward;
        let truncated = !terminated && self.steps >= world.config.max_steps;
        let mut metrics = None;
        if terminated || truncated {
            self.done = true;
            metrics = Some(EpisodeMetrics {
                success,
                spl: spl(success, episode.geodesic_distance_m, self.walked_m),
                sna: sna(success, episode.oracle_action_count, self.steps),
                distance_to_goal: after,
                num_actions: self.steps,
                collisions: self.collisions,
                episode_return: self.episode_return,
                episode_length: self.steps,
            });
        }
        Ok(StepOutcome { reward, terminated, truncated, collided, metrics })
    }

    /// Whether a STOP here would succeed: on the goal node, or at a geodesic distance below
    /// `success_distance_m` (strictly, as habitat-lab's `Success` measure compares it: with
    /// SoundSpaces' 1.0 m that is one 0.5 m step on Replica's grid, the goal node on MP3D's 1 m one).
    pub fn goal_reached(&self, success_distance_m: f32) -> bool {
        match (&self.episode, &self.goal) {
            (Some(episode), Some(goal)) => {
                self.node == episode.goal_node
                    || goal.distances.get(self.node as usize).is_some_and(|&d| d < success_distance_m)
            }
            _ => false,
        }
    }

    /// Geodesic distance from the current node to the goal, metres.
    pub fn distance_to_goal(&self) -> f32 {
        match &self.goal {
            Some(goal) => goal.distances[self.node as usize],
            None => f32::NAN,
        }
    }

    /// The oracle's next action from the current state.
    pub fn oracle_action(&self) -> Action {
        match &self.goal {
            Some(goal) => match &self.assets {
                Some(assets) => goal.oracle.next_action(&assets.nav, self.node, self.heading).unwrap_or(Action::Stop),
                None => Action::Stop,
            },
            None => Action::Stop,
        }
    }

    /// The goal in the agent's frame: [euclidean floor distance (m), angle (rad, positive to the
    /// left, 0 straight ahead, 0 on the goal)]. The `pointgoal` observation and the `goal_vector`
    /// info both come from here.
    pub fn goal_vector(&self) -> Result<[f32; 2]> {
        let (Some(assets), Some(episode)) = (&self.assets, &self.episode) else {
            return Err(Error::State("goal_vector before reset".into()));
        };
        let here = assets.nav.position(self.node)?;
        let there = assets.nav.position(episode.goal_node)?;
        let delta = there - here;
        let distance = (delta.x * delta.x + delta.z * delta.z).sqrt();
        let forward = self.heading.forward();
        // Left of the facing direction (y up, right-handed): forward rotated +90° about y.
        let left_dir = crate::math::Vec3::new(forward.z, 0.0, -forward.x);
        let angle = (delta.dot(left_dir)).atan2(delta.dot(forward));
        Ok([distance, if distance > 0.0 { angle } else { 0.0 }])
    }
}

/// The first draw of an episode (see [`Env::draw`]).
// A short-lived return value: boxing the RNG would allocate on every reset for nothing.
#[allow(clippy::large_enum_variant)]
enum Draw<'w> {
    /// The dataset's episode.
    Dataset(&'w Episode),
    /// A generated episode: its RNG, after drawing the scene index.
    Generated { rng: ChaCha8Rng, scene: u32 },
}

/// Episode `k` of a generated stream in `scene` with `sound`: goals drawn from the scene's source
/// pool until one hosts an episode of the rule (or of the curriculum's `range`).
fn draw_episode(
    world: &World,
    scene: &SceneAssets,
    k: u64,
    sound: &str,
    range: Option<DistanceRange>,
    rng: &mut ChaCha8Rng,
) -> Result<Episode> {
    draw_until_hosted(&scene.name, || {
        let goal = scene.source_nodes[rng.random_range(0..scene.source_nodes.len())];
        let goal_data = world.goal(scene, goal)?;
        let draw = EpisodeDraw {
            episode_id: k,
            scene: &scene.name,
            nav: &scene.nav,
            goal_node: goal,
            goal_distances: &goal_data.distances,
            sound,
        };
        match range {
            Some(range) => sample_episode_in_range(rng, draw, range).map(Some),
            None => sample_episode(rng, draw),
        }
    })
}
