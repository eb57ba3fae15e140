"""The training loop: rollout → GAE → PPO update → log → checkpoint, for one process or one DD-PPO rank.

Reading order follows CleanRL's ``ppo.py``: set-up (seeding, env, policy, optimizer, storage), then per
update (:meth:`Trainer.run`): anneal lr and clip range, collect ``num_steps`` steps from every env
(:class:`Collector`; SAME_STEP autoreset, see :mod:`dmtf.rollout`), GAE, ``epochs`` × minibatches of
recurrent PPO, logging (:class:`RunLog`), checkpoints (docs/ARCHITECTURE.md, "The learner").
"""

from __future__ import annotations

import concurrent.futures
import copy
import json
import math
import os
import random
import time
from collections import defaultdict, deque
from collections.abc import Callable
from pathlib import Path
from typing import Any

import numpy as np
import torch

from dmtf.checkpoint import (
    CheckpointError,
    load_checkpoint,
    load_policy_state,
    save_checkpoint,
    set_rng_state,
)
from dmtf.config import Config, PPOConfig, sound_colouring
from dmtf.curriculum import DistanceCurriculum
from dmtf.distributed import DistContext, all_reduce_gradients, broadcast_parameters, parameter_digests
from dmtf.envs import RANK_SEED_STRIDE, finished_episodes, make_vector_env
from dmtf.models import build_policy, count_parameters
from dmtf.models.encoders import ObsSpec
from dmtf.models.policy import ActorCritic
from dmtf.ppo import amp_context, explained_variance, ppo_update
from dmtf.rollout import Rollout, compute_gae

EnvState = tuple[dict[str, np.ndarray], dict[str, Any], torch.Tensor, torch.Tensor]
"""What a rollout continues from: (observations, infos, GRU state, episode starts)."""
CHECKPOINT_NAME = "checkpoint.pt"
"""File name of the (latest) checkpoint inside the output directory."""
SNAPSHOT_DIR = "snapshots"
"""Where ``train.snapshot_interval`` keeps copies of the checkpoint, under the output directory."""
EPISODE_WINDOW = 100
"""Training episodes over which each episode statistic (``infos["episode"]``) is averaged for logs."""


def resolve_device(name: str) -> torch.device:
    """``auto`` → CUDA when available, else CPU; ``cuda`` without a GPU raises RuntimeError."""
    if name == "cuda" and not torch.cuda.is_available():
        raise RuntimeError("train.device is 'cuda' but torch sees no CUDA device")
    return torch.device("cuda" if name == "cuda" or (name == "auto" and torch.cuda.is_available()) else "cpu")


def ensure_writable(out: Path) -> None:
    """Create ``out`` and prove it writable (raises OSError naming it) before any training work."""
    try:
        out.mkdir(parents=True, exist_ok=True)
        # One probe per process: the ranks of a distributed run probe the same folder at once.
        probe = out / f".write-probe-{os.getpid()}"
        probe.write_bytes(b"ok")
        probe.unlink()
    except OSError as exc:
        raise OSError(f"output directory {str(out)!r} is not writable: {exc.strerror or exc}") from None


def stack_final_obs(final_obs: np.ndarray, ended: np.ndarray) -> dict[str, np.ndarray]:
    """The last observations of the envs in ``ended`` (from ``infos["final_obs"]``) as one batch."""
    rows = [final_obs[i] for i in np.flatnonzero(ended)]
    return {k: np.stack([row[k] for row in rows]) for k in rows[0]}


class Collector:
    """Collects one rollout at a time from ``env`` (CleanRL's rollout phase): :meth:`collect` fills a
    preallocated :class:`Rollout` with ``num_steps`` steps of every env and returns it with V(obs
    after the last step), for GAE. :meth:`reset` starts the envs' episodes; ``on_episodes(infos,
    done)`` is called with the infos of every step where an episode ended. This one collects when
    asked, with the policy it is given; :class:`OverlappedCollector` collects ahead in a thread."""

    def __init__(
        self,
        env,
        rollouts: list[Rollout],
        *,
        ppo: PPOConfig,
        action_rng: torch.Generator,
        on_episodes: Callable[[dict[str, Any], np.ndarray], None],
        timing: dict[str, float],
    ) -> None:
        self.env, self.rollouts, self.ppo = env, rollouts, ppo
        self.action_rng, self.on_episodes, self.timing = action_rng, on_episodes, timing
        self.device = rollouts[0].values.device
        self.state: EnvState | None = None

    def reset(self, seed: int) -> None:
        """Reset every env with ``seed``; KeyError naming the infos the rollout stores that the env
        does not give (the learning aids' ground truth)."""
        obs, infos = self.env.reset(seed=seed)
        missing = sorted(set(self.rollouts[0].targets) - set(infos))
        if missing:
            raise KeyError(
                f"env gives no infos {missing}, which the learning aids in cfg.aids need "
                "(avsim envs give them with goal_info=True / oracle_actions=True)"
            )
        n, hidden_size = self.rollouts[0].num_envs, self.rollouts[0].hiddens.shape[-1]
        hidden = torch.zeros(1, n, hidden_size, device=self.device)
        self.state = (obs, infos, hidden, torch.ones(n, device=self.device))

    def collect(self, policy: ActorCritic, *, ahead: bool = False) -> tuple[Rollout, torch.Tensor]:
        """The next rollout, acted with ``policy``, and V(obs after its last step). ``ahead``: another
        rollout will be asked for (:class:`OverlappedCollector` starts it now)."""
        return self._fill(policy, self.rollouts[0])

    def wait(self) -> None:
        """Return once no rollout is being collected (this collector never collects in the background)."""

    def close(self) -> None:
        """Finish any rollout still being collected."""

    def _fill(self, policy: ActorCritic, ro: Rollout) -> tuple[Rollout, torch.Tensor]:
        assert self.state is not None, "Collector.reset first"
        obs, infos, hidden, starts = self.state
        dev, amp, gamma = self.device, self.ppo.amp, self.ppo.gamma
        for t in range(self.ppo.num_steps):
            tic = time.perf_counter()
            obs_t = ro.write_obs(t, obs)
            for key, buf in ro.targets.items():  # ground truth of obs_t arrives with it in infos
                buf[t].copy_(torch.from_numpy(np.asarray(infos[key])))
            ro.hiddens[t].copy_(hidden[0])
            ro.episode_starts[t].copy_(starts)
            with amp_context(dev, amp):
                action, log_prob, value, hidden = policy.act(obs_t, hidden, starts, generator=self.action_rng)
            ro.actions[t], ro.log_probs[t], ro.values[t] = action, log_prob, value
            actions = action.cpu().numpy()
            toc = time.perf_counter()
            obs, reward, terminated, truncated, infos = self.env.step(actions)
            tac = time.perf_counter()
            done = np.logical_or(terminated, truncated)
            ro.rewards[t].copy_(torch.from_numpy(np.asarray(reward, np.float32)))
            ro.dones[t].copy_(torch.from_numpy(done))
            cut = np.logical_and(truncated, np.logical_not(terminated))
            if self.ppo.bootstrap_truncated and cut.any():
                # The time limit, not the task, ended these episodes: add γ·V(final obs) to the reward.
                final = {
                    k: torch.from_numpy(v).to(dev)
                    for k, v in stack_final_obs(infos["final_obs"], cut).items()
                }
                rows = torch.from_numpy(np.flatnonzero(cut)).to(dev)
                with amp_context(dev, amp):
                    v_final = policy.get_value(final, hidden[:, rows], torch.zeros(len(rows), device=dev))
                ro.rewards[t, rows] += gamma * v_final
            if done.any():
                self.on_episodes(infos, done)
            starts = torch.from_numpy(done.astype(np.float32)).to(dev)
            self.timing["act"] += toc - tic + time.perf_counter() - tac
            self.timing["env"] += tac - toc
        with amp_context(dev, amp):
            next_obs = {k: torch.from_numpy(np.asarray(obs[k])).to(dev) for k in ro.obs}
            next_value = policy.get_value(next_obs, hidden, starts)
        self.state = (obs, infos, hidden, starts)
        return ro, next_value


class OverlappedCollector(Collector):
    """``train.overlap_rollout``: while PPO updates on one rollout, the next is collected into the
    other of two rollouts in a second thread (the env step and torch release the GIL), acting with a
    copy of the policy from before the update (a one-update policy lag, which PPO's ratio and
    clipping absorb). The first rollout is collected on-policy. Only the collector thread draws
    actions, so a seed still fixes the run (docs/ARCHITECTURE.md, "The learner")."""

    def __init__(self, env, rollouts: list[Rollout], *, policy: ActorCritic, **kwargs: Any) -> None:
        super().__init__(env, rollouts, **kwargs)
        self.actor = copy.deepcopy(policy).eval()
        self.pool = concurrent.futures.ThreadPoolExecutor(1, thread_name_prefix="dmtf-rollout")
        self.pending: concurrent.futures.Future | None = None
        self.slot = 0  # the rollout the next collect returns

    def collect(self, policy: ActorCritic, *, ahead: bool = False) -> tuple[Rollout, torch.Tensor]:
        """The rollout collected during the last update (the first: now, with ``policy``); with
        ``ahead``, the next one starts in the background with a snapshot of ``policy``."""
        if self.pending is None:
            ready = self._fill(policy, self.rollouts[self.slot])
        else:
            ready, self.pending = self.pending.result(), None
        if ahead:
            self.slot = 1 - self.slot
            self.actor.load_state_dict(policy.state_dict())
            self.pending = self.pool.submit(self._fill, self.actor, self.rollouts[self.slot])
        return ready

    def wait(self) -> None:
        """Return once the rollout collected in the background is complete (it stays for the next
        :meth:`collect`): the log and the checkpoint read what its episodes wrote."""
        if self.pending is not None:
            self.pending.result()

    def close(self) -> None:
        self.wait()  # an interrupted run: let the collector finish its steps
        self.pool.shutdown()


class RunLog:
    """What a run reports: the tqdm bar, TensorBoard, the wall-time split, the windows of episode
    statistics (every key of ``infos["episode"]``) and the summary. Rank 0 writes; other ranks
    only keep the statistics. Use as a context manager (it closes the bar and the writer)."""

    def __init__(
        self,
        out: Path,
        *,
        main: bool,
        progress: bool,
        total_frames: int,
        step: int,
        desc: str,
        timing: dict[str, float],
    ) -> None:
        self.out, self.main = out, main
        self.timing = timing  # wall seconds of env, act and update; the collector adds to it
        self.episodes: defaultdict[str, deque] = defaultdict(lambda: deque(maxlen=EPISODE_WINDOW))
        self.start_step, self.t_start = step, time.perf_counter()
        self.first_update_at: float | None = (
            None  # wall clock, s since the epoch (benchmarks/second_start.py)
        )
        self.writer = self.bar = None
        if main:
            from torch.utils.tensorboard import SummaryWriter

            self.writer = SummaryWriter(str(out / "tb"))
            if progress:
                from tqdm import tqdm

                self.bar = tqdm(total=total_frames, initial=step, unit="frame", dynamic_ncols=True, desc=desc)

    def __enter__(self) -> RunLog:
        return self

    def __exit__(self, *exc: object) -> None:
        if self.bar is not None:
            self.bar.close()
        if self.writer is not None:
            self.writer.close()

    def record_episode(self, episode: dict[str, np.ndarray], i: int) -> None:
        """Add env ``i``'s finished episode (one row of ``infos["episode"]``) to the windows."""
        for k, v in episode.items():
            self.episodes[k].append(float(v[i]))

    def metrics(self) -> dict[str, float]:
        """The mean of each episode statistic over its window."""
        return {k: float(np.mean(v)) for k, v in self.episodes.items() if v}

    def elapsed(self) -> float:
        return max(time.perf_counter() - self.t_start, 1e-9)

    def update_starts(self) -> None:
        if self.first_update_at is None:
            self.first_update_at = time.time()

    def log(
        self, step: int, stats: dict[str, float], *, write: bool, charts: dict[str, float], stage: str = ""
    ) -> None:
        """After an update: TensorBoard (when ``write``): losses, episode metrics, frame rate, the
        wall-time split and ``charts`` (lr, clip, curriculum stage); the bar, with R, SR and SPL
        (and the curriculum ``stage``, e.g. ``1/3``)."""
        if not self.main:
            return
        elapsed, metrics = self.elapsed(), self.metrics()
        if write:
            scalars = {f"losses/{k}": v for k, v in stats.items()} | {
                f"metrics/{k}": v for k, v in metrics.items()
            }
            scalars["metrics/window_episodes"] = len(next(iter(self.episodes.values()), ()))
            scalars["charts/fps"] = (step - self.start_step) / elapsed
            scalars |= {f"charts/{k}": v for k, v in charts.items()}
            scalars |= {f"charts/{part}_time_share": s / elapsed for part, s in self.timing.items()}
            for tag, value in scalars.items():
                self.writer.add_scalar(tag, value, step)
        if self.bar is not None:
            self.bar.update(step - self.bar.n)
            postfix = {  # tqdm shows the frame rate itself; the banner explains these keys
                "R": f"{metrics.get('r', float('nan')):.2f}",
                "SR": f"{metrics.get('success', float('nan')):.2f}",
                "SPL": f"{metrics.get('spl', float('nan')):.2f}",
            }
            if stage:
                postfix["stage"] = stage
            self.bar.set_postfix(postfix, refresh=False)

    def summary(self, run: dict[str, Any]) -> dict[str, Any]:
        """The run summary: ``run``'s entries (its ``step`` among them), then frame rate, wall-time
        split and episode means; written to ``summary.json`` by rank 0."""
        elapsed = self.elapsed()
        summary: dict[str, Any] = {
            **run,
            "fps": (run["step"] - self.start_step) / elapsed,
            "time_split": {k: v / elapsed for k, v in self.timing.items()},
            "env_time_share": self.timing["env"] / elapsed,
            "first_update_at": self.first_update_at,
            "episodes": self.metrics(),
        }
        if self.main:
            (self.out / "summary.json").write_text(json.dumps(summary, indent=2))
        return summary


class Trainer:
    """One training run (one rank of it when distributed). Call :meth:`run`."""

    def __init__(self, cfg: Config, *, resume: bool = False, ctx: DistContext | None = None) -> None:
        self.cfg, self.ctx = cfg, ctx or DistContext()
        self.out = Path(cfg.train.out)
        self.device = resolve_device(cfg.train.device)
        if cfg.train.torch_threads > 0:
            torch.set_num_threads(cfg.train.torch_threads)
        seed = cfg.train.seed + self.ctx.rank * RANK_SEED_STRIDE
        random.seed(seed)
        np.random.seed(seed % 2**32)  # noqa: NPY002 (global RNG)
        torch.manual_seed(seed)
        # Own generators for action sampling and minibatch shuffles: with train.overlap_rollout they
        # run in two threads at once, and a shared global generator would make runs irreproducible.
        self.action_rng = torch.Generator(self.device).manual_seed(seed)
        self.update_rng = torch.Generator(self.device).manual_seed(seed + 1)
        # --- env: the aids' ground truth arrives in the infos
        aids = cfg.aids
        self.goal_info = aids.goal_head_coef > 0 or aids.set_matching_coef > 0
        self.oracle_info = aids.set_matching_coef > 0
        infos = {"oracle_actions": True} if self.oracle_info else {}
        infos |= {"goal_info": True} if self.goal_info else {}
        infos |= sound_colouring(cfg)
        self.env = make_vector_env(cfg, rank=self.ctx.rank, extra=infos)
        self.num_envs = self.env.num_envs
        space = self.env.single_observation_space
        # --- policy, optimizer: what the model sees and does comes from the env's spaces
        self.spec = ObsSpec.from_space(space)
        self.policy = build_policy(
            cfg.model.variant, self.spec, cfg.model, cfg.aids, num_actions=int(self.env.single_action_space.n)
        ).to(self.device)
        self.optimizer = torch.optim.Adam(self.policy.parameters(), lr=cfg.ppo.lr, eps=cfg.ppo.adam_eps)
        self.scaler = (
            torch.amp.GradScaler("cuda") if self.device.type == "cuda" and cfg.ppo.amp == "fp16" else None
        )
        self.frames_per_update = cfg.ppo.num_steps * self.num_envs * self.ctx.world_size
        self.num_updates = max(1, math.ceil(cfg.train.total_steps / self.frames_per_update))
        self.update, self.step = 0, 0
        # --- learning aids
        self.curriculum = (
            DistanceCurriculum(
                aids.curriculum,
                min_m=aids.curriculum_min_m,
                threshold=aids.curriculum_threshold,
                window=aids.curriculum_window,
            )
            if aids.curriculum
            else None
        )
        self.episode_stage = np.zeros(self.num_envs, np.int64)  # curriculum stage each episode began in
        self.lr = cfg.ppo.lr
        self.log: RunLog | None = None
        self.collector = self._collector(space)
        if resume:
            self._resume()
        elif self.ctx.enabled:
            broadcast_parameters(self.policy)

    def _collector(self, space) -> Collector:
        """Rollout storage (two when the next rollout is collected during the update) and its collector."""
        cfg = self.cfg
        obs_shapes = {
            k: (tuple(space[k].shape), torch.uint8 if space[k].dtype == np.uint8 else torch.float32)
            for k in self.spec.sensors
        }
        target_shapes: dict[str, tuple[tuple[int, ...], torch.dtype]] = {}
        if self.goal_info:
            target_shapes["goal_vector"] = ((2,), torch.float32)
        if self.oracle_info:
            target_shapes["oracle_action"] = ((), torch.long)
        rollouts = [
            Rollout(
                num_steps=cfg.ppo.num_steps,
                num_envs=self.num_envs,
                obs_shapes=obs_shapes,
                target_shapes=target_shapes,
                hidden_size=cfg.model.hidden_size,
                device=self.device,
            )
            for _ in range(2 if cfg.train.overlap_rollout else 1)
        ]
        self.timing = {"env": 0.0, "act": 0.0, "update": 0.0}
        common = dict(
            ppo=cfg.ppo, action_rng=self.action_rng, on_episodes=self._record_episodes, timing=self.timing
        )
        if cfg.train.overlap_rollout:
            return OverlappedCollector(self.env, rollouts, policy=self.policy, **common)
        return Collector(self.env, rollouts, **common)

    # ------------------------------------------------------------------ checkpoints
    def _resume(self) -> None:
        path = self.out / CHECKPOINT_NAME
        ck = load_checkpoint(path, map_location=self.device)
        for section in ("model", "aids"):
            want, have = self.cfg.to_dict()[section], ck["config"].get(section, {})
            diff = sorted(k for k in set(want) | set(have) if want.get(k) != have.get(k))
            if diff and section == "model":
                raise CheckpointError(
                    f"checkpoint {str(path)!r} was trained with a different model: "
                    + ", ".join(f"model.{k}={have.get(k)!r} (now {want.get(k)!r})" for k in diff)
                )
        load_policy_state(self.policy, ck, path)
        try:
            self.optimizer.load_state_dict(ck["optimizer"])
        except (ValueError, KeyError) as exc:
            raise CheckpointError(
                f"checkpoint {str(path)!r}: optimizer state does not match: {exc}"
            ) from None
        self.update, self.step = int(ck["update"]), int(ck["step"])
        self.lr = float(self.optimizer.param_groups[0]["lr"])  # the annealed lr, even if no update follows
        set_rng_state(ck["rng"])
        if self.curriculum is not None and "curriculum" in ck.get("extra", {}):
            self.curriculum.load_state_dict(ck["extra"]["curriculum"])
        if self.ctx.rank:
            torch.manual_seed(self.cfg.train.seed + self.ctx.rank * RANK_SEED_STRIDE + self.update)

    def save(self, path: Path | None = None) -> Path | None:
        """Write the checkpoint atomically (rank 0 only), to ``path`` or the run's latest."""
        if not self.ctx.is_main:
            return None
        extra = {"curriculum": self.curriculum.state_dict()} if self.curriculum is not None else {}
        return save_checkpoint(
            path or self.out / CHECKPOINT_NAME,
            state_dict=self.policy.state_dict(),
            optimizer=self.optimizer.state_dict(),
            config=self.cfg.to_dict(),
            step=self.step,
            update=self.update,
            extra=extra,
        )

    def snapshot(self) -> Path | None:
        """A kept copy of the checkpoint at this step, ``snapshots/checkpoint-<frames>.pt`` (rank 0)."""
        if not self.ctx.is_main:
            return None
        (self.out / SNAPSHOT_DIR).mkdir(parents=True, exist_ok=True)
        return self.save(self.out / SNAPSHOT_DIR / f"checkpoint-{self.step:09d}.pt")

    def _record_episodes(self, infos: dict[str, Any], done: np.ndarray) -> None:
        """The statistics of the episodes that ended (into the run log's windows) and the curriculum."""
        ended = finished_episodes(infos)
        if ended is None:
            return
        episode, mask = ended
        stage_now = self.curriculum.stage if self.curriculum is not None else 0
        advanced = False
        for i in np.flatnonzero(done & mask):
            if self.log is not None:
                self.log.record_episode(episode, i)
            if self.curriculum is not None:
                advanced |= self.curriculum.record(float(episode["success"][i]), int(self.episode_stage[i]))
        self.episode_stage[done] = stage_now  # the new episodes began under the range of this step
        if advanced:
            self.curriculum.apply(self.env)
            if self.log is not None:
                self.log.episodes.clear()  # the statistics describe the current stage only

    def _anneal(self) -> float:
        """Set this update's learning rate; return its clip range (both linear in the update index,
        so a resumed run continues the schedule)."""
        ppo, frac = self.cfg.ppo, 1.0 - self.update / self.num_updates
        self.lr = ppo.lr * frac if ppo.linear_lr_decay else ppo.lr
        for group in self.optimizer.param_groups:
            group["lr"] = self.lr
        return ppo.clip_coef * frac if ppo.linear_clip_decay else ppo.clip_coef

    def _ppo_update(
        self, ro: Rollout, *, advantages: torch.Tensor, returns: torch.Tensor, clip: float
    ) -> dict[str, float]:
        cfg = self.cfg
        self.policy.train()
        stats = ppo_update(
            self.policy,
            self.optimizer,
            ro,
            advantages=advantages,
            returns=returns,
            cfg=cfg.ppo,
            aids=cfg.aids,
            clip_coef=clip,
            scaler=self.scaler,
            amp_mode=cfg.ppo.amp,
            sync_gradients=all_reduce_gradients if self.ctx.enabled else None,
            generator=self.update_rng,
        )
        stats["explained_variance"] = explained_variance(ro.values.flatten(), returns.flatten())
        self.policy.eval()
        return stats

    # ------------------------------------------------------------------ the loop
    def run(self) -> dict[str, Any]:
        """Train until ``total_steps`` (or ``max_updates`` this run); returns the run summary."""
        cfg, main, ppo = self.cfg, self.ctx.is_main, self.cfg.ppo
        total_frames, limit = self.num_updates * self.frames_per_update, cfg.train.max_updates
        stop_at = self.num_updates if limit <= 0 else min(self.num_updates, self.update + limit)
        self.log = log = RunLog(
            self.out, main=main, progress=cfg.train.progress, total_frames=total_frames, step=self.step,
            desc=cfg.model.variant, timing=self.timing,
        )  # fmt: skip
        if self.curriculum is not None:
            self.curriculum.apply(self.env)
        self.policy.eval()
        stats: dict[str, float] = {}
        try:
            with log:
                self.collector.reset(seed=cfg.train.seed + self.ctx.rank * RANK_SEED_STRIDE + self.update)
                while self.update < stop_at:
                    clip = self._anneal()  # --- schedule
                    # --- rollout (with overlap_rollout: collected during the last update)
                    ro, next_value = self.collector.collect(self.policy, ahead=self.update + 1 < stop_at)
                    tic = time.perf_counter()
                    log.update_starts()
                    advantages, returns = compute_gae(  # --- GAE
                        rewards=ro.rewards,
                        values=ro.values,
                        dones=ro.dones,
                        next_value=next_value,
                        gamma=ppo.gamma,
                        gae_lambda=ppo.gae_lambda,
                    )
                    stats = self._ppo_update(ro, advantages=advantages, returns=returns, clip=clip)  # --- PPO
                    log.timing["update"] += time.perf_counter() - tic
                    self.collector.wait()  # the next rollout's episodes are in the log and curriculum
                    self.update += 1
                    self.step += self.frames_per_update
                    self._log(stats, clip)  # --- logging and checkpoints (plumbing)
                    if main and self.update % cfg.train.checkpoint_interval == 0:
                        self.save()
                    keep = cfg.train.snapshot_interval
                    if main and keep and self.update % keep == 0:
                        self.snapshot()
        except KeyboardInterrupt:
            if main:
                self.save()
                print(f"\ninterrupted: checkpoint at step {self.step} in {self.out / CHECKPOINT_NAME}")
            raise
        finally:
            self.collector.close()
        self.save()
        summary = log.summary(self._run_facts(stats))
        self.env.close()
        return summary

    def _log(self, stats: dict[str, float], clip: float) -> None:
        charts = {"lr": self.lr, "clip": clip}
        stage = ""
        if self.curriculum is not None:
            charts["curriculum_stage"] = self.curriculum.stage
            stage = f"{self.curriculum.stage}/{len(self.curriculum.max_distances_m)}"
        write = self.update % self.cfg.train.log_interval == 0
        assert self.log is not None
        self.log.log(self.step, stats, write=write, charts=charts, stage=stage)

    def _run_facts(self, stats: dict[str, float]) -> dict[str, Any]:
        """What the summary says of the run besides its timing and episodes."""
        facts: dict[str, Any] = {
            "variant": self.cfg.model.variant,
            "parameters": count_parameters(self.policy),
            "step": self.step,
            "update": self.update,
            "num_updates": self.num_updates,
            "lr": self.lr,
            "curriculum_stage": None if self.curriculum is None else self.curriculum.stage,
            "world_size": self.ctx.world_size,
            "losses": stats,
            "config": self.cfg.to_dict(),
        }
        if self.ctx.enabled:
            facts["parameter_digests"] = parameter_digests(self.policy)
        return facts
