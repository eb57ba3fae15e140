"""Typed training configuration: dataclasses, presets, config files and dotted overrides.

A :class:`Config` has five sections (``env``, ``model``, ``ppo``, ``aids``, ``train``). It is built
from a preset, then a TOML/JSON file, then ``--set section.key=value`` overrides, in that order. Every
key and type is checked before any work starts: an unknown key or a wrong type raises
:class:`ConfigError` naming the key and the expected type. ``[env]`` holds the env's own keyword
arguments besides ``id`` and ``num_envs``; this module declares none of them (the env checks them,
avsim through ``avsim.check_config``: docs/ARCHITECTURE.md, "The learner").
"""

from __future__ import annotations

import copy
import dataclasses
import functools
import json
import typing
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any

import tomllib


class ConfigError(ValueError):
    """A configuration key, type or value is invalid; the message names the key."""


@dataclass
class EnvConfig:
    """The vector environment (docs/ARCHITECTURE.md, "The learner"): a Gymnasium id, how many envs,
    and the env's own keyword arguments, handed to ``gymnasium.make_vec`` unchanged.

    In a file or an override every ``[env]`` key other than ``id`` and ``num_envs`` is one of those
    keyword arguments (``--set env.hfov=70``, ``[env] preset = "mp3d"``), typed as the value parses;
    for avsim's ids they are checked by ``avsim.check_config`` (``avsim.CONFIG_KEYS``; the error
    names the key), for any other id by the env when it is built.
    """

    id: str = "avsim/AudioGoal-v0"
    """Gymnasium id passed to ``gymnasium.make_vec`` (``module:Id-v0`` imports ``module`` first)."""
    num_envs: int = 4
    """Environments stepped in parallel per process (per rank when distributed)."""
    kwargs: dict[str, Any] = field(default_factory=dict)
    """The env's keyword arguments (for avsim: any of ``avsim.CONFIG_KEYS`` except the ones the
    learner sets itself, :data:`LEARNER_ENV_KEYS`); a key left out takes the env's default."""


LEARNER_ENV_KEYS = ("seed", "autoreset_mode")
"""Env keyword arguments the learner sets itself: the seed from ``train.seed`` (offset by rank),
and Gymnasium's SAME_STEP autoreset, the one :mod:`dmtf.rollout` implements."""


@dataclass
class ModelConfig:
    """The policy network (docs/ARCHITECTURE.md, "The learner")."""

    variant: str = "dmtf"
    """Policy variant by name (see ``dmtf.models.VARIANTS``)."""
    hidden_size: int = 512
    """GRU hidden size."""
    feature_size: int = 512
    """Output size of each AV-Nav CNN encoder (and of the mean/product projections)."""
    d_model: int = 256
    """Transformer width (DMTF and self-attention fusion)."""
    num_heads: int = 2
    """Attention heads."""
    ff_dim: int = 384
    """Transformer feed-forward width."""
    num_encoder_layers: int = 2
    """Encoder layers per modality (DMTF ENSA) or in the self-attention fusion."""
    num_decoder_layers: int = 2
    """Multi-target decoder layers (DMTF MTI)."""
    num_queries: int = 4
    """Learned target queries T (DMTF); the ``dmtf-wo-mti`` variant forces 1."""
    patch_size: int = 16
    """Square patch side in pixels / spectrogram bins (DMTF patch embedding)."""
    dropout: float = 0.0
    """Dropout inside transformer layers."""


@dataclass
class PPOConfig:
    """Recurrent PPO; defaults are SoundSpaces AV-Nav's."""

    num_steps: int = 150
    """Environment steps per rollout (per env)."""
    epochs: int = 4
    """PPO epochs over each rollout."""
    num_minibatches: int = 1
    """Minibatches per epoch, made of whole GRU sequences."""
    sequence_length: int = 0
    """Steps per replayed GRU sequence (backpropagation through time); each starts from the state
    stored while acting. 0: the whole rollout (``num_steps``), as SoundSpaces; must divide it."""
    clip_coef: float = 0.1
    """Surrogate clipping range ε."""
    clip_value_loss: bool = True
    """Clip the value update to ±ε around the old value."""
    value_coef: float = 0.5
    """Value-loss coefficient."""
    entropy_coef: float = 0.2
    """Entropy-bonus coefficient (SoundSpaces' value)."""
    lr: float = 2.5e-4
    """Adam learning rate at the start."""
    adam_eps: float = 1e-5
    """Adam epsilon."""
    max_grad_norm: float = 0.5
    """Global gradient-norm clip."""
    gamma: float = 0.99
    """Discount factor γ."""
    gae_lambda: float = 0.95
    """GAE λ."""
    linear_lr_decay: bool = True
    """Decay the learning rate linearly to 0 over training."""
    linear_clip_decay: bool = True
    """Decay the clip range linearly to 0 over training."""
    normalize_advantages: bool = False
    """Normalise advantages per minibatch."""
    bootstrap_truncated: bool = True
    """Bootstrap V(final observation) where the time limit cut an episode (correct for a
    time-unaware policy); False treats truncation as terminal, as SoundSpaces does."""
    amp: str = "bf16"
    """Mixed precision on CUDA: ``off``, ``bf16`` or ``fp16`` (with GradScaler). Ignored on CPU."""


@dataclass
class AidsConfig:
    """Optional learning aids (each off by default; see :mod:`dmtf.auxiliary`, :mod:`dmtf.curriculum`)."""

    goal_head_coef: float = 0.0
    """Weight of the auxiliary goal-prediction loss (SAVi's goal descriptor); 0 disables it."""
    set_matching_coef: float = 0.0
    """Weight of the DMTF set-matching loss on the target queries (DMTF variants only); 0 disables it."""
    curriculum: tuple[float, ...] = ()
    """Longest start–goal geodesic distance (m) of each curriculum stage, increasing; empty: no
    curriculum. After the last stage episodes follow the env's own distribution."""
    curriculum_min_m: float = 1.0
    """Shortest start–goal geodesic distance (m) during the curriculum."""
    curriculum_threshold: float = 0.5
    """Training success rate that moves the curriculum to the next stage."""
    curriculum_window: int = 100
    """Episodes of the current stage over which that success rate is measured."""


@dataclass
class TrainConfig:
    """The training run."""

    total_steps: int = 1_000_000
    """Environment steps (frames) over all envs and ranks."""
    seed: int = 0
    """Seed for torch/numpy/python RNGs and the env (offset by rank)."""
    device: str = "auto"
    """``auto`` (CUDA when available), ``cpu`` or ``cuda``."""
    out: str = "runs/dmtf"
    """Output directory: checkpoints, TensorBoard events, reports."""
    checkpoint_interval: int = 50
    """Updates between checkpoints (a final one is always written)."""
    snapshot_interval: int = 0
    """Updates between kept copies of the checkpoint, ``<out>/snapshots/checkpoint-<frames>.pt``
    (0: none), for learning curves evaluated afterwards (``benchmarks/budget.py``)."""
    log_interval: int = 1
    """Updates between TensorBoard writes."""
    eval_episodes: int = 10
    """Episodes per setting in the short evaluation at the end (0 disables it)."""
    eval_splits: tuple[str, ...] = ("val",)
    """Splits for the final evaluation."""
    eval_scenes: int = 8
    """Scenes of each held-out split (val, test) in the final evaluation when the env has no
    ``benchmark`` (a benchmark's splits bring their own homes and fixed episodes); the training
    split is evaluated on the ``env.num_scenes`` scenes it trained on."""
    eval_max_steps: int = 500
    """Episode step limit of the final evaluation (SoundSpaces' 500, whatever the training limit);
    0 keeps the env's."""
    eval_baselines: tuple[str, ...] = ("random", "goal-follower", "oracle")
    """Baseline agents evaluated on the same episodes next to the trained policy at the end."""
    torch_threads: int = 0
    """``torch.set_num_threads`` value (0 leaves torch's default). On a 2-core machine 1 is
    fastest: idle OpenMP threads spin and take the cores from the env's worker threads."""
    overlap_rollout: bool = False
    """Collect the next rollout while PPO updates on the last one (two threads; the env step and
    torch release the GIL). The next rollout then acts with the policy from before the update: a
    one-update policy lag, which PPO's ratio and clipping absorb."""
    augment_level_db: float = 0.0
    """Training envs hear each episode's sound at a level uniform in ± this many dB of the bank's
    (the env key of the same name; 0: off, as in every ``paper-*`` preset). Evaluation never does."""
    augment_tilt_db_per_octave: float = 0.0
    """The same for the sound's spectral tilt about 1 kHz, dB per octave (0: off)."""
    augment_lowpass_min_hz: float = 0.0
    """And a low-pass (24 dB per octave) with its corner log-uniform between this and 16 kHz, Hz
    (0: off)."""
    progress: bool = True
    """Show a tqdm progress bar."""
    max_updates: int = 0
    """Stop this invocation after this many updates (0: run to total_steps); resume later with --resume."""


COLOURING_KEYS = tuple(f.name for f in dataclasses.fields(TrainConfig) if f.name.startswith("augment_"))
"""``train.augment_*``: the env keys, of the same names, that colour the training envs' sounds
(:func:`sound_colouring`). Only the trainer passes them, so ``[env]`` may not hold them: there
they would colour the evaluations too."""


def sound_colouring(cfg: Config) -> dict[str, float]:
    """The env keys that colour the training envs' sounds, those that are set: every
    :data:`COLOURING_KEYS` field of ``cfg.train``, passed under its own name (each episode's level,
    spectral tilt and low-pass drawn afresh). Only the trainer adds them: evaluations build their
    envs from ``cfg.env`` and hear every sound as it is."""
    return {name: float(value) for name in COLOURING_KEYS if (value := getattr(cfg.train, name))}


@dataclass
class Config:
    """A full training configuration."""

    env: EnvConfig = field(default_factory=EnvConfig)
    """The vector environment."""
    model: ModelConfig = field(default_factory=ModelConfig)
    """The policy network."""
    ppo: PPOConfig = field(default_factory=PPOConfig)
    """PPO hyper-parameters."""
    aids: AidsConfig = field(default_factory=AidsConfig)
    """Optional learning aids."""
    train: TrainConfig = field(default_factory=TrainConfig)
    """The run itself."""

    def to_dict(self) -> dict[str, dict[str, Any]]:
        """Plain nested dict (tuples become lists), safe for JSON and ``torch.load(weights_only=True)``."""
        out: dict[str, dict[str, Any]] = {}
        for section in dataclasses.fields(self):
            values = dataclasses.asdict(getattr(self, section.name))
            out[section.name] = {k: list(v) if isinstance(v, tuple) else v for k, v in values.items()}
        env = out["env"]
        env.update(env.pop("kwargs"))  # the file layout: the env's keyword arguments sit in [env]
        return out


def _small_dmtf(cfg: Config) -> None:
    m = cfg.model
    m.hidden_size, m.feature_size, m.d_model, m.num_heads, m.ff_dim = 128, 128, 64, 2, 128
    m.num_encoder_layers, m.num_decoder_layers = 1, 1


def _task(preset: str, sounds: str, sample_rate: int, size: int) -> dict[str, Any]:
    """The env settings every preset names itself (scene family, split, sounds, sensors, RIR rate,
    image size), so that a preset trains on the same task whatever the env's defaults become."""
    return {
        "preset": preset,
        "split": "train",
        "sounds": sounds,
        "sensors": ["depth", "spectrogram"],
        "sample_rate": sample_rate,
        "width": size,
        "height": size,
        "success_distance_m": 0.0,  # STOP on the goal node (named in every report)
    }


def _preset_cpu_default() -> Config:
    cfg = Config()
    cfg.env.num_envs = 16
    # Traced acoustic fields kept on disk (cache_dir): a second run over the same homes skips them.
    # The Replica-shaped benchmark: its nine train homes, tested on the fixed episodes of its
    # unseen val and test homes (docs/ARCHITECTURE.md, "Benchmarks"). Training episodes stop at 150
    # steps; the evaluation allows SoundSpaces' 500 (train.eval_max_steps).
    cfg.env.kwargs = {
        **_task("replica", "heard", sample_rate=16000, size=64),
        "benchmark": "replica",
        "max_steps": 150,
        "cache_dir": "~/.cache/avsim",
    }
    _small_dmtf(cfg)
    # Short-run PPO settings (measured on AudioPointGoal: the SoundSpaces ones collapse onto STOP in the
    # first 50k frames): higher lr, small entropy bonus, normalised advantages. 16 envs × 64 steps
    # replayed as 16-step GRU sequences keep per-operation overhead small (docs/BENCHMARKS.md).
    cfg.ppo.num_steps, cfg.ppo.sequence_length, cfg.ppo.num_minibatches = 64, 16, 2
    cfg.ppo.lr, cfg.ppo.entropy_coef, cfg.ppo.normalize_advantages = 5e-4, 0.02, True
    # Two epochs and the next rollout collected during the update: 2.0× the frames/s of four epochs
    # collected in turn (docs/BENCHMARKS.md, "Learner"), at about the same SR per frame.
    cfg.ppo.epochs, cfg.train.overlap_rollout = 2, True
    # Learning aids (docs/BENCHMARKS.md, "Learning aids"): the goal head teaches the encoders where
    # the sound comes from; the curriculum makes the first successes (and so STOP) easy to find.
    cfg.aids.goal_head_coef, cfg.aids.curriculum = 0.5, (2.0, 4.0, 7.0)
    # 1M frames: the whole main job inside 30 minutes on an idle 2-core machine (docs/BENCHMARKS.md).
    # One torch thread: idle OpenMP threads spin and take the second core from the env's workers
    # (measured 3× slower with two).
    cfg.train.total_steps, cfg.train.out, cfg.train.torch_threads = 1_000_000, "runs/cpu-default", 1
    # Evaluated on the 1,000 fixed episodes of the unseen val and test homes, next to the random,
    # goal-follower and oracle agents on the same episodes.
    cfg.train.eval_episodes, cfg.train.eval_splits = 1000, ("val", "test")
    return cfg


CPU_BENCH_FRAMES = 2_007_040
"""Training frames of a plain learning-benchmark cell (``cpu-bench``): the measured budget, eight
snapshot copies of 250,880 frames (``docs/BENCHMARKS.md``, "The paper's tables at CPU scale")."""
CPU_BENCH_AIDED_FRAMES = 500_000
"""Training frames of an aided cell (``cpu-bench-aided``), whose grid was run at this budget."""


def _preset_cpu_bench() -> Config:
    cfg = _preset_cpu_default()
    # The learning benchmark's cells (benchmarks/learning.py): cpu-default's task and learner.
    cfg.train.out = "runs/cpu-bench"
    # Cells train as the paper trains: plain PPO, no learning aids (the goal head would hand every
    # fusion the same privileged direction signal).
    cfg.aids = AidsConfig()
    # Budget: the measured one (benchmarks/budget.py, docs/results/replica/budget/dmtf-heard-s0.json).
    # DMTF heard, seed 0, run for 2,007,040 frames: test SR 0.3 % at 0.25M and 0.5M frames, 66.7 % at
    # 0.75M, 88.0 % at 1M and 89.7 / 90.7 / 95.0 / 92.0 % at 1.25M-2M, where it stops rising (the
    # last two copies lie inside each other's 300-episode Wilson interval).
    # Every variant gets the same frames; the learning rate anneals over them, so the run is the
    # budget and a shorter one is not a copy of it (see cpu-bench-aided for 500,000 frames).
    cfg.train.total_steps = CPU_BENCH_FRAMES
    return cfg


def _preset_cpu_bench_aided() -> Config:
    cfg = _preset_cpu_bench()
    # The aided grid, a table of its own (docs/results/aided/): plain PPO does not learn on the
    # benchmark in 500,000 frames (DMTF unheard, seed 0: test SR 0.2 %, its training
    # episodes end in a STOP after ~20 steps), so the grid that fits a CPU session keeps the main
    # job's learning aids, which apply to every variant alike. The grid was run at 500,000 frames
    # to fit a CPU session, where a cell is still learning: DMTF unheard (sound colouring on) tests
    # 61.7 / 61.4 / 60.9 % there and 76.8 / 78.2 / 79.2 % at 1,000,000 frames
    # (docs/results/aided-coloured-1m/), so aided cells compare only at one budget.
    cfg.aids = _preset_cpu_default().aids
    cfg.train.total_steps, cfg.train.out = CPU_BENCH_AIDED_FRAMES, "runs/cpu-bench-aided"
    return cfg


WAYPOINT_ENV_ID = "avsim/AudioGoalWaypoint-v0"
"""avsim's waypoint env (AV-WaN's maps observed, an action per action-map cell; docs/ARCHITECTURE.md,
"Maps and waypoints"), which the AV-WaN presets train on."""


def _avwan_decisions(frames: int) -> int:
    """AV-WaN's waypoint decisions for a DMTF budget of ``frames``, by the papers' update ratio."""
    return frames * AVWAN_UPDATES // PAPER_UPDATES["replica"]


def _preset_cpu_avwan() -> Config:
    cfg = _preset_cpu_bench()
    # AV-WaN at the learning benchmark's scale: cpu-bench's task (benchmark homes, 64 px, 16 kHz, STOP
    # on the goal node, so its cells pair with the other rows episode by episode), learner (plain PPO,
    # no aids) and model widths (128), on the waypoint env. A frame is one waypoint decision, as
    # AV-WaN's trainer counts them (ppo_trainer.py: count_steps += num_envs per env step of its
    # MapNavEnv); each issues up to 10 low-level steps, which the episode statistics, the step limit
    # and SPL / SNA count.
    cfg.env.id, cfg.model.variant = WAYPOINT_ENV_ID, "av-wan"
    # Its net reads the spectrogram and the maps; depth only feeds the maps (ENCODE_DEPTH: False in
    # av_wan/config/audionav/*/train_with_am.yaml), and the env renders it for them unasked.
    cfg.env.kwargs["sensors"] = ["spectrogram"]
    # RL.DISTANCE_REWARD_SCALE 0.25 (train_with_am.yaml): part of AV-WaN's recipe, kept at any scale.
    cfg.env.kwargs["distance_reward_scale"] = 0.25
    cfg.train.out = "runs/cpu-avwan"
    # Budget: the papers' own ratio. AV-WaN trains 10,000 updates of 5 envs × 150 decisions, the DMTF
    # authors 80,000 updates of 5 envs × 150 low-level steps (Replica): one decision per eight of
    # DMTF's frames. So cpu-avwan takes an eighth of cpu-bench's frames (250,880 decisions, each up to
    # ten low-level steps).
    cfg.train.total_steps = _avwan_decisions(cfg.train.total_steps)
    # The baseline agents act with low-level actions, which the waypoint env reads as cells: the
    # final evaluation scores AV-WaN alone (the Table 1 rows compare them on the same episodes).
    cfg.train.eval_baselines = ()
    return cfg


def _preset_cpu_avwan_aided() -> Config:
    cfg = _preset_cpu_avwan()
    # AV-WaN's cells of the aided grid (cpu-bench-aided): the main job's learning aids, as every row,
    # and an eighth of that grid's frames in decisions (see cpu-avwan).
    cfg.aids = _preset_cpu_default().aids
    cfg.train.total_steps = _avwan_decisions(CPU_BENCH_AIDED_FRAMES)
    cfg.train.out = "runs/cpu-avwan-aided"
    return cfg


AVWAN_UPDATES = 10_000
"""PPO updates of AV-WaN's runs, Replica and MP3D alike (``NUM_UPDATES`` in
``ss_baselines/av_wan/config/audionav/{replica,mp3d}/train_with_am.yaml``)."""


def _preset_paper_avwan(dataset: str, sounds: str) -> Config:
    """AV-WaN's training setup on ``dataset`` with ``sounds`` (``heard`` or ``multiple``), on avsim's
    benchmark of that shape and its waypoint env.

    Sources (github.com/facebookresearch/sound-spaces): ``ss_baselines/av_wan/config/audionav/
    <dataset>/train_with_am.yaml`` (envs, updates, reward scale, PPO), ``configs/audionav/av_wan/
    <dataset>/audiogoal.yaml`` (128×128 depth, RIR rate, 500-step limit, ``SUCCESS_DISTANCE`` 1.0, map
    sizes), ``ss_baselines/av_wan/config/default.py`` (``MASKING``, ``PREDICTION_INTERVAL``, map
    defaults), ``ss_baselines/av_nav/ppo/ppo.py`` (PPO's ``use_normalized_advantage`` and
    ``use_clipped_value_loss`` defaults, True), ``ss_baselines/av_wan/ppo/ppo_trainer.py`` (frames
    are waypoint decisions; masks zero on every ``done``, so a time-limit cut is terminal). The
    repository has one training config per dataset; its unheard models train on the ``multiple``
    sounds with the same values (README: the ``test_multiple_unheard`` split for evaluation).
    """
    cfg = Config()
    e, m, p, t = cfg.env, cfg.model, cfg.ppo, cfg.train
    e.id = WAYPOINT_ENV_ID
    # NUM_PROCESSES 5 (both datasets); RIR_SAMPLING_RATE 44100 (Replica) / 16000 (MP3D); 128×128 depth.
    e.num_envs, rate = 5, (44100 if dataset == "replica" else 16000)
    e.kwargs = {
        **_task(dataset, sounds, sample_rate=rate, size=128),
        "benchmark": dataset,
        # SENSORS ["DEPTH_SENSOR"], ENCODE_DEPTH False: depth feeds the maps only (the env renders it
        # for them); the net reads the spectrogram (GOAL_SENSOR_UUID) and the maps.
        "sensors": ["spectrogram"],
        "max_steps": 500,  # ENVIRONMENT.MAX_EPISODE_STEPS, low-level steps
        "success_distance_m": 1.0,  # TASK.SUCCESS.SUCCESS_DISTANCE
        "distance_reward_scale": 0.25,  # RL.DISTANCE_REWARD_SCALE (SLACK −0.01, SUCCESS 10: the env's)
        "cache_dir": "~/.cache/avsim",  # as the other presets: a second run over the same homes skips tracing
    }
    # The maps are the env's, at AV-WaN's sizes for the grid (audiogoal.yaml, default.py): geometric
    # 200 × 200 (Replica, 0.5 m grid; MP3D's 1 m grid: 400 × 400, internal 500² / 1200² cells of
    # 0.1 m), acoustic 20 × 20 (one cell per node), action map 9 × 9 (81 actions, 40 = STOP),
    # PREDICTION_INTERVAL 10 low-level steps per waypoint.
    m.variant, m.hidden_size, m.feature_size = "av-wan", 512, 512  # RL.PPO.hidden_size
    # train_with_am.yaml RL.PPO: clip 0.1, 4 epochs, 1 minibatch, value 0.5, entropy 0.02, lr 2.5e-4,
    # eps 1e-5, grad norm 0.5, 150 steps, γ 0.99, τ 0.95, linear lr and clip decay.
    p.num_steps, p.epochs, p.num_minibatches, p.sequence_length = 150, 4, 1, 0
    p.clip_coef, p.value_coef, p.entropy_coef, p.adam_eps, p.max_grad_norm = 0.1, 0.5, 0.02, 1e-5, 0.5
    p.lr, p.gamma, p.gae_lambda = 2.5e-4, 0.99, 0.95
    p.linear_lr_decay, p.linear_clip_decay = True, True
    p.normalize_advantages, p.clip_value_loss = True, True  # av_nav/ppo/ppo.py defaults
    p.bootstrap_truncated = False  # SoundSpaces' time-limit semantics; True is the correct bootstrap
    p.amp = "off"  # fp32, as SoundSpaces trains
    t.total_steps = AVWAN_UPDATES * e.num_envs * p.num_steps  # waypoint decisions
    setting = "" if sounds == "heard" else "-unheard"
    t.out, t.checkpoint_interval = f"runs/paper-avwan-{dataset}{setting}", 50  # CHECKPOINT_INTERVAL 50
    t.eval_episodes, t.eval_splits = 100, ("val", "test")
    t.eval_baselines = ()  # low-level agents cannot act on the waypoint env (see cpu-avwan)
    return cfg


PAPER_UPDATES = {"replica": 80_000, "mp3d": 40_000}
"""PPO updates of the DMTF authors' runs (``NUM_UPDATES`` in their ``train_*/audiogoal_depth.yaml``).
The paper's text says 100,000 updates for MP3D; its released yaml says 40,000. The presets follow
the yaml, the configuration the authors' code runs (``--set train.total_steps=150000000`` gives the
text's 100,000 × 10 envs × 150 steps)."""


def _preset_paper(dataset: str, sounds: str, soundspaces_data: bool = False) -> Config:
    """The DMTF authors' training setup on ``dataset`` with ``sounds`` (``heard`` or ``multiple``).

    Sources (github.com/zzzmmm-svg/DMTF, ``main code/``): ``av_nav/config/<dataset>/train_<setting>/
    audiogoal_depth.yaml`` (envs, updates, PPO), ``configs/<dataset>/audiogoal.yaml`` (128×128 depth,
    RIR rate, 500-step limit, ``SUCCESS_DISTANCE`` 0.2), ``av_nav/rl/ppo/policy.py`` (the transformer
    they build); github.com/facebookresearch/sound-spaces ``ss_baselines/av_nav/ppo/ppo_trainer.py``
    (PPO built without ``use_normalized_advantage``, so the class default True; masks zero on every
    ``done``, so a time-limit cut is terminal).
    """
    cfg = Config()
    e, m, p, t = cfg.env, cfg.model, cfg.ppo, cfg.train
    # The authors' own data (soundspaces-*): SoundSpaces' scenes and RIRs under env.data_root.
    scenes = f"soundspaces-{dataset}" if soundspaces_data else dataset
    # NUM_PROCESSES 5 (Replica) / 10 (MP3D); RIR_SAMPLING_RATE 44100 / 16000; 128×128 depth.
    e.num_envs, rate = (5, 44100) if dataset == "replica" else (10, 16000)
    # SUCCESS_DISTANCE 0.2 m on a 0.5 m / 1.0 m grid: STOP on the goal node, our default rule.
    e.kwargs = {
        **_task(scenes, sounds, sample_rate=rate, size=128),
        **({} if soundspaces_data else {"benchmark": dataset}),
        "max_steps": 500,
        "success_distance_m": 0.0,
    }
    # policy.py: Transformer(d_model=256, nhead=2, dim_feedforward=384, dropout=0.5,
    # num_encoder_layers=6, num_decoder_layers=6); GRU hidden_size 512 (the yaml).
    m.variant, m.hidden_size, m.feature_size = "dmtf", 512, 512
    m.d_model, m.num_heads, m.ff_dim, m.dropout = 256, 2, 384, 0.5
    m.num_encoder_layers, m.num_decoder_layers = 6, 6
    # train_*/audiogoal_depth.yaml: clip 0.1, 4 epochs, 1 minibatch, value 0.5, entropy 0.2, eps 1e-5,
    # grad norm 0.5, 150 steps, γ 0.99, τ 0.95, linear lr and clip decay (all also our defaults); lr
    # 1e-4 Replica heard, 8e-5 Replica unheard, 5e-5 MP3D (the repository holds MP3D's unheard config
    # only; its lr is used for heard too).
    p.num_steps, p.epochs, p.num_minibatches, p.sequence_length = 150, 4, 1, 0
    p.clip_coef, p.value_coef, p.entropy_coef, p.adam_eps, p.max_grad_norm = 0.1, 0.5, 0.2, 1e-5, 0.5
    p.gamma, p.gae_lambda, p.linear_lr_decay, p.linear_clip_decay = 0.99, 0.95, True, True
    p.lr = {"replica": 1e-4 if sounds == "heard" else 8e-5, "mp3d": 5e-5}[dataset]
    p.normalize_advantages = True
    p.bootstrap_truncated = False  # SoundSpaces' time-limit semantics; True is the correct bootstrap
    p.amp = "off"  # SoundSpaces trains in fp32; ppo.amp=bf16 is the faster option on a GPU
    t.total_steps = PAPER_UPDATES[dataset] * e.num_envs * p.num_steps
    setting = "" if sounds == "heard" else "-unheard"
    source = "soundspaces" if soundspaces_data else "paper"
    t.out, t.checkpoint_interval = f"runs/{source}-{dataset}{setting}", 50
    t.eval_episodes, t.eval_splits = 100, ("val", "test")
    e.kwargs["cache_dir"] = "~/.cache/avsim"  # as cpu-default: a second run over the same homes skips tracing
    return cfg


PRESETS: dict[str, typing.Callable[[], Config]] = {
    "cpu-default": _preset_cpu_default,
    "cpu-bench": _preset_cpu_bench,
    "cpu-bench-aided": _preset_cpu_bench_aided,
    "cpu-avwan": _preset_cpu_avwan,
    "cpu-avwan-aided": _preset_cpu_avwan_aided,
    "paper-replica": lambda: _preset_paper("replica", "heard"),
    "paper-replica-unheard": lambda: _preset_paper("replica", "multiple"),
    "paper-mp3d": lambda: _preset_paper("mp3d", "heard"),
    "paper-mp3d-unheard": lambda: _preset_paper("mp3d", "multiple"),
    "paper-avwan-replica": lambda: _preset_paper_avwan("replica", "heard"),
    "paper-avwan-replica-unheard": lambda: _preset_paper_avwan("replica", "multiple"),
    "paper-avwan-mp3d": lambda: _preset_paper_avwan("mp3d", "heard"),
    "paper-avwan-mp3d-unheard": lambda: _preset_paper_avwan("mp3d", "multiple"),
    "soundspaces-replica": lambda: _preset_paper("replica", "heard", soundspaces_data=True),
    "soundspaces-replica-unheard": lambda: _preset_paper("replica", "multiple", soundspaces_data=True),
    "soundspaces-mp3d": lambda: _preset_paper("mp3d", "heard", soundspaces_data=True),
    "soundspaces-mp3d-unheard": lambda: _preset_paper("mp3d", "multiple", soundspaces_data=True),
}
"""Named starting points: a small CPU run, the paper's Replica / Matterport3D runs, heard and
unheard (trained on the split's many sounds, tested on unseen ones), on procedural scenes
(``paper-*``) or on SoundSpaces' data (``soundspaces-*``, with ``--set env.data_root=PATH``);
AV-WaN's runs on the waypoint env (``paper-avwan-*``) and at the learning benchmark's scale
(``cpu-avwan``)."""


def preset(name: str) -> Config:
    """A fresh :class:`Config` for preset ``name``; unknown names raise :class:`ConfigError`."""
    if name not in PRESETS:
        raise ConfigError(f"unknown preset {name!r}; valid presets: {', '.join(PRESETS)}")
    return PRESETS[name]()


# ----------------------------------------------------------------------------- typed assignment


def _type_name(tp: Any) -> str:
    if typing.get_origin(tp) is tuple:
        return f"list of {typing.get_args(tp)[0].__name__}"
    return getattr(tp, "__name__", str(tp))


def _coerce(key: str, value: Any, tp: Any) -> Any:
    """``value`` as type ``tp`` (file values: exact types, int accepted for float), else ConfigError."""
    bad = ConfigError(f"config key {key!r} expects {_type_name(tp)}, got {value!r} ({type(value).__name__})")
    if typing.get_origin(tp) is tuple:
        (item,) = typing.get_args(tp)[:1]
        if not isinstance(value, list | tuple):
            raise bad
        return tuple(_coerce(key, v, item) for v in value)
    if tp is float:
        if isinstance(value, bool) or not isinstance(value, int | float):
            raise bad
        return float(value)
    if tp is int and isinstance(value, bool):
        raise bad
    if not isinstance(value, tp):
        raise bad
    return value


def _parse_text(key: str, text: str, tp: Any) -> Any:
    """A command-line string parsed as type ``tp`` (``a,b`` for lists, true/false for bools)."""
    try:
        if typing.get_origin(tp) is tuple:
            (item,) = typing.get_args(tp)[:1]
            return tuple(_parse_text(key, s.strip(), item) for s in text.split(",") if s.strip())
        if tp is bool:
            low = text.strip().lower()
            if low not in ("true", "false", "1", "0", "yes", "no"):
                raise ValueError(text)
            return low in ("true", "1", "yes")
        if tp is int:
            return int(text.replace("_", ""))
        if tp is float:
            return float(text)
        return text
    except ValueError:
        raise ConfigError(f"config key {key!r} expects {_type_name(tp)}, got {text!r}") from None


def _section_hints(section: Any) -> dict[str, Any]:
    return typing.get_type_hints(type(section))


FORMER_ENV_UNSET = {"max_steps": 0, "num_scenes": 0, "sources_per_scene": 0}
"""Values with which config files and checkpoints written before ``[env]`` passed its keys through
said "the env's default" (besides an empty string, which still does): such a key is left out."""


@functools.cache
def _env_defaults() -> dict[str, Any]:
    """avsim's env settings at their defaults (each key's type for parsing ``--set`` text), or {}
    where avsim is not installed."""
    try:
        import avsim
    except ImportError:
        return {}
    return avsim.check_config({})


def _parse_env_text(key: str, text: str) -> Any:
    """A command-line value of an env keyword argument, typed as avsim's default of ``key`` is
    (``a,b`` for lists, true/false for bools); for keys avsim does not have, as the text parses as
    a TOML value, else a comma-separated list when it holds a comma, else the text itself. Empty
    text is None: the env's default."""
    if not text.strip():
        return None
    defaults = _env_defaults()
    default = defaults.get(key)
    if isinstance(default, bool | int | float):
        return _parse_text(f"env.{key}", text, type(default))
    if isinstance(default, list):
        return [s.strip() for s in text.split(",") if s.strip()]
    if isinstance(default, str) or (key in defaults and default is None):  # a name, or a path
        return text
    try:
        return tomllib.loads(f"value = {text}")["value"]
    except tomllib.TOMLDecodeError:
        return [s.strip() for s in text.split(",") if s.strip()] if "," in text else text


def _set_env_kwarg(env: EnvConfig, key: str, value: Any) -> None:
    former_unset = type(value) is int and key in FORMER_ENV_UNSET and value == FORMER_ENV_UNSET[key]
    if value is None or (isinstance(value, str) and not value) or former_unset:
        env.kwargs.pop(key, None)  # the env's default
    else:
        env.kwargs[key] = list(value) if isinstance(value, tuple) else value


def _set(cfg: Config, dotted: str, value: Any, from_text: bool) -> None:
    parts = dotted.split(".")
    sections = {f.name: getattr(cfg, f.name) for f in dataclasses.fields(cfg)}
    if len(parts) != 2 or parts[0] not in sections:
        raise ConfigError(
            f"unknown config key {dotted!r}; keys look like SECTION.KEY with SECTION in {', '.join(sections)}"
        )
    section = sections[parts[0]]
    hints = _section_hints(section)
    if isinstance(section, EnvConfig) and parts[1] not in ("id", "num_envs"):
        # Every other [env] key is one of the env's keyword arguments (checked by validate).
        parsed = _parse_env_text(parts[1], value) if from_text else value
        _set_env_kwarg(section, parts[1], parsed)
        return
    if parts[1] not in hints:
        raise ConfigError(f"unknown config key {dotted!r}; valid keys in [{parts[0]}]: {', '.join(hints)}")
    tp = hints[parts[1]]
    parsed = _parse_text(dotted, value, tp) if from_text else _coerce(dotted, value, tp)
    setattr(section, parts[1], parsed)


def apply_mapping(cfg: Config, data: dict[str, Any]) -> Config:
    """Apply a nested mapping (as read from TOML/JSON) onto ``cfg`` with strict key and type checks."""
    if not isinstance(data, dict):
        raise ConfigError(f"a config file must hold a table of sections, got {type(data).__name__}")
    for name, values in data.items():
        if not isinstance(values, dict):
            raise ConfigError(f"config section {name!r} must be a table, got {values!r}")
        for key, value in values.items():
            _set(cfg, f"{name}.{key}", value, from_text=False)
    return cfg


def load_file(cfg: Config, path: str | Path) -> Config:
    """Apply a ``.toml`` or ``.json`` config file onto ``cfg``."""
    path = Path(path)
    try:
        raw = path.read_bytes()
    except OSError as exc:
        raise ConfigError(f"cannot read config file {str(path)!r}: {exc.strerror}") from None
    try:
        data = json.loads(raw) if path.suffix == ".json" else tomllib.loads(raw.decode())
    except (ValueError, UnicodeDecodeError) as exc:
        raise ConfigError(f"config file {str(path)!r} is not valid {path.suffix or 'TOML'}: {exc}") from None
    return apply_mapping(cfg, data)


def apply_overrides(cfg: Config, overrides: list[str]) -> Config:
    """Apply ``section.key=value`` strings (command-line ``--set``) onto ``cfg``."""
    for item in overrides:
        if "=" not in item:
            raise ConfigError(f"override {item!r} must look like section.key=value")
        key, value = item.split("=", 1)
        _set(cfg, key.strip(), value, from_text=True)
    return cfg


def from_dict(data: dict[str, Any]) -> Config:
    """Rebuild a :class:`Config` from :meth:`Config.to_dict` output (e.g. from a checkpoint)."""
    return validate(apply_mapping(Config(), copy.deepcopy(data)))


SOUND_SETTINGS = ("heard", "multiple", "files")
"""The env's sound settings (``sounds``); :data:`SOUND_ALIASES` gives other names for some."""
_CHOICES: dict[str, tuple[Any, ...]] = {
    "ppo.amp": ("off", "bf16", "fp16"),
    "train.device": ("auto", "cpu", "cuda"),
}
SOUND_ALIASES = {"unheard": "multiple"}
"""Other names of the sound settings (the paper's tables say "unheard" for ``multiple``)."""


def sound_setting(name: str) -> str:
    """The sound setting ``name`` stands for (``unheard`` → ``multiple``); raises :class:`ConfigError`
    naming the valid names for anything else."""
    setting = SOUND_ALIASES.get(name, name)
    if setting not in SOUND_SETTINGS:
        valid = ", ".join([*SOUND_SETTINGS, *SOUND_ALIASES])
        raise ConfigError(f"unknown sound setting {name!r}; valid: {valid}")
    return setting


def check_env(env: EnvConfig) -> dict[str, Any]:
    """The env's whole configuration as ``gymnasium.make_vec`` will build it (its registration's
    keyword arguments, then ``env.kwargs``; for avsim's ids every setting, checked and with the
    defaults filled in by ``avsim.check_config``); raises :class:`ConfigError` naming a bad key."""
    import gymnasium

    learner_set = [k for k in LEARNER_ENV_KEYS if k in env.kwargs]
    if learner_set:
        raise ConfigError(
            f"config key 'env.{learner_set[0]}' is set by the learner (the seed from train.seed, "
            "SAME_STEP autoreset); leave it out"
        )
    colouring = [k for k in COLOURING_KEYS if k in env.kwargs]
    if colouring:
        raise ConfigError(
            f"config key 'env.{colouring[0]}' would colour the evaluations' sounds as well; set "
            f"'train.{colouring[0]}', which colours the training envs only"
        )
    if not env.id.startswith("avsim/"):
        # Another env (a test's fake, a user's own) checks its keyword arguments when it is built.
        try:
            registered = gymnasium.spec(env.id).kwargs
        except (gymnasium.error.Error, ImportError):
            registered = {}  # make_vec names what is wrong with the id when the env is built
        return {**registered, **env.kwargs}
    try:
        import avsim
    except ImportError as exc:
        raise ImportError(
            f"env.id {env.id!r} needs the avsim package with its native module "
            f"(run `maturin develop --release`): {exc}"
        ) from None
    try:
        return avsim.check_config({**gymnasium.spec(env.id).kwargs, **env.kwargs})
    except gymnasium.error.Error as exc:
        raise ConfigError(f"config key 'env.id': {exc}") from None
    except ValueError as exc:
        raise ConfigError(f"[env] ({env.id}, checked by avsim.check_config): {exc}") from None


def _check_sound_colouring(cfg: Config) -> None:
    """``train.augment_*`` checked as the training envs will be built (avsim's ids: by
    ``avsim.check_config``, beside the env's own keys); raises :class:`ConfigError` naming the key."""
    colouring = sound_colouring(cfg)
    if not colouring or not cfg.env.id.startswith("avsim/"):
        return
    import gymnasium

    import avsim

    env = {**gymnasium.spec(cfg.env.id).kwargs, **cfg.env.kwargs}
    for key, value in colouring.items():
        try:
            avsim.check_config({**env, key: value})
        except ValueError as exc:
            raise ConfigError(f"config key 'train.{key}' ({value!r}): {exc}") from None


def validate(cfg: Config) -> Config:
    """Check value ranges and choices (the env's through :func:`check_env`); returns ``cfg`` or
    raises :class:`ConfigError`. The policy variant's name is checked where variants are
    registered (:func:`dmtf.models.build_policy`; the CLIs check it first)."""
    sounds = cfg.env.kwargs.get("sounds")
    if isinstance(sounds, str) and sounds in SOUND_ALIASES:
        cfg.env.kwargs["sounds"] = SOUND_ALIASES[sounds]
    check_env(cfg.env)
    _check_sound_colouring(cfg)
    for dotted, choices in _CHOICES.items():
        sec, key = dotted.split(".")
        value = getattr(getattr(cfg, sec), key)
        if value not in choices:
            raise ConfigError(f"config key {dotted!r} must be one of {choices}, got {value!r}")
    positive = [
        "env.num_envs",
        "model.hidden_size",
        "model.feature_size",
        "model.d_model",
        "model.num_heads",
        "model.ff_dim",
        "model.num_queries",
        "model.patch_size",
        "ppo.num_steps",
        "ppo.epochs",
        "ppo.num_minibatches",
        "ppo.lr",
        "train.total_steps",
        "train.checkpoint_interval",
        "train.eval_scenes",
        "train.log_interval",
    ]
    for dotted in positive:
        sec, key = dotted.split(".")
        if getattr(getattr(cfg, sec), key) <= 0:
            raise ConfigError(f"config key {dotted!r} must be > 0, got {getattr(getattr(cfg, sec), key)!r}")
    if cfg.model.variant.startswith("dmtf") and cfg.model.num_decoder_layers < 1:
        raise ConfigError(
            f"config key 'model.num_decoder_layers' must be >= 1 for {cfg.model.variant!r}, "
            f"got {cfg.model.num_decoder_layers}"
        )
    if cfg.model.d_model % cfg.model.num_heads:
        raise ConfigError(
            f"config key 'model.d_model' ({cfg.model.d_model}) must be divisible by "
            f"model.num_heads ({cfg.model.num_heads})"
        )
    length = cfg.ppo.sequence_length
    if length < 0 or (length and cfg.ppo.num_steps % length):
        raise ConfigError(
            f"config key 'ppo.sequence_length' ({length}) must divide ppo.num_steps ({cfg.ppo.num_steps}) "
            "(0: the whole rollout)"
        )
    sequences = cfg.env.num_envs * (cfg.ppo.num_steps // (length or cfg.ppo.num_steps))
    if sequences % cfg.ppo.num_minibatches:
        raise ConfigError(
            f"config key 'ppo.num_minibatches' ({cfg.ppo.num_minibatches}) must divide the {sequences} "
            "GRU sequences of a rollout (env.num_envs × ppo.num_steps / ppo.sequence_length)"
        )
    a = cfg.aids
    for dotted in ("aids.goal_head_coef", "aids.set_matching_coef"):
        if getattr(a, dotted.split(".")[1]) < 0:
            raise ConfigError(f"config key {dotted!r} must be >= 0 (0 disables the loss)")
    if a.curriculum:
        if any(d <= 0 for d in a.curriculum) or list(a.curriculum) != sorted(set(a.curriculum)):
            raise ConfigError(
                f"config key 'aids.curriculum' must increase and be > 0 m, got {list(a.curriculum)}"
            )
        if not 0 < a.curriculum_min_m <= a.curriculum[0]:
            raise ConfigError(
                f"config key 'aids.curriculum_min_m' ({a.curriculum_min_m}) must lie in "
                f"(0, {a.curriculum[0]}]"
            )
        if not 0 < a.curriculum_threshold <= 1 or a.curriculum_window < 1:
            raise ConfigError(
                "config keys 'aids.curriculum_threshold' in (0, 1] and 'aids.curriculum_window' >= 1"
            )
    for dotted in ("ppo.gamma", "ppo.gae_lambda"):
        sec, key = dotted.split(".")
        if not 0.0 <= getattr(getattr(cfg, sec), key) <= 1.0:
            raise ConfigError(f"config key {dotted!r} must lie in [0, 1]")
    return cfg
