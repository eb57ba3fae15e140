"""The training loop: rollout → GAE → PPO update → log → checkpoint, for one process or one DD-PPO rank.

Reading order follows CleanRL's ``ppo.py``: set-up (seeding, env, policy, optimizer, storage), then per
update: anneal lr and clip range, collect ``num_steps`` steps from every env (SAME_STEP autoreset, see
:mod:`dmtf.rollout`), GAE, ``epochs`` × minibatches of recurrent PPO, logging, checkpoints.
"""

from __future__ import annotations

import concurrent.futures
import copy
import json
import math
import os
import random
import time
from collections import deque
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
from dmtf.config import Config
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
EPISODE_KEYS = ("r", "l", "success", "spl", "sna", "distance_to_goal", "collisions")
"""Episode statistics averaged over the last 100 training episodes for logging."""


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
        self.env = make_vector_env(
            cfg, rank=self.ctx.rank, oracle_actions=self.oracle_info or None, goal_info=self.goal_info
        )
        self.num_envs = self.env.num_envs
        space = self.env.single_observation_space
        # --- policy, optimizer
        self.spec = ObsSpec.from_space(space, tuple(cfg.env.sensors), cfg.env.sample_rate)
        self.policy = build_policy(cfg.model.variant, self.spec, cfg.model, cfg.aids).to(self.device)
        self.optimizer = torch.optim.Adam(self.policy.parameters(), lr=cfg.ppo.lr, eps=cfg.ppo.adam_eps)
        self.scaler = (
            torch.amp.GradScaler("cuda") if self.device.type == "cuda" and cfg.ppo.amp == "fp16" else None
        )
        # --- storage
        obs_shapes = {
            k: (tuple(space[k].shape), torch.uint8 if space[k].dtype == np.uint8 else torch.float32)
            for k in cfg.env.sensors
        }
        target_shapes: dict[str, tuple[tuple[int, ...], torch.dtype]] = {}
        if self.goal_info:
            target_shapes["goal_vector"] = ((2,), torch.float32)
        if self.oracle_info:
            target_shapes["oracle_action"] = ((), torch.long)
        # Two rollouts when the next one is collected during the update (double buffering).
        self.rollouts = [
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
        self.actor: ActorCritic | None = None
        self.pool: concurrent.futures.ThreadPoolExecutor | None = None
        if cfg.train.overlap_rollout:
            self.actor = copy.deepcopy(self.policy).eval()
            self.pool = concurrent.futures.ThreadPoolExecutor(1, thread_name_prefix="dmtf-rollout")
        self.frames_per_update = cfg.ppo.num_steps * self.num_envs * self.ctx.world_size
        self.num_updates = max(1, math.ceil(cfg.train.total_steps / self.frames_per_update))
        self.update, self.step = 0, 0
        # --- learning aids, episode statistics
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
        self.episodes: dict[str, deque] = {k: deque(maxlen=100) for k in EPISODE_KEYS}
        self.lr = cfg.ppo.lr
        self.timing = {"env": 0.0, "act": 0.0, "update": 0.0}
        if resume:
            self._resume()
        elif self.ctx.enabled:
            broadcast_parameters(self.policy)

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

    def save(self) -> Path | None:
        """Write the checkpoint atomically (rank 0 only)."""
        if not self.ctx.is_main:
            return None
        extra = {"curriculum": self.curriculum.state_dict()} if self.curriculum is not None else {}
        return save_checkpoint(
            self.out / CHECKPOINT_NAME,
            state_dict=self.policy.state_dict(),
            optimizer=self.optimizer.state_dict(),
            config=self.cfg.to_dict(),
            step=self.step,
            update=self.update,
            extra=extra,
        )

    # ------------------------------------------------------------------ rollout (algorithm: data collection)
    def _collect(self, policy: ActorCritic, ro: Rollout, state: EnvState) -> tuple[EnvState, torch.Tensor]:
        """Fill ``ro`` with ``num_steps`` steps of every env acting with ``policy``; returns the state
        to continue from and V(obs after the last step) for GAE."""
        obs, infos, hidden, starts = state
        dev, amp, gamma = self.device, self.cfg.ppo.amp, self.cfg.ppo.gamma
        bootstrap = self.cfg.ppo.bootstrap_truncated
        for t in range(self.cfg.ppo.num_steps):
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
            if bootstrap and cut.any():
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
                self._record_episodes(infos, done)
            starts = torch.from_numpy(done.astype(np.float32)).to(dev)
            self.timing["act"] += toc - tic + time.perf_counter() - tac
            self.timing["env"] += tac - toc
        with amp_context(dev, amp):
            next_obs = {k: torch.from_numpy(np.asarray(obs[k])).to(dev) for k in ro.obs}
            next_value = policy.get_value(next_obs, hidden, starts)
        return (obs, infos, hidden, starts), next_value

    def _collect_in_background(self, ro: Rollout, state: EnvState) -> concurrent.futures.Future:
        """Start collecting into ``ro`` with a snapshot of the current policy (the one-update lag of
        ``train.overlap_rollout``); the env step and torch release the GIL, so this overlaps the update."""
        assert self.actor is not None and self.pool is not None
        self.actor.load_state_dict(self.policy.state_dict())
        return self.pool.submit(self._collect, self.actor, ro, state)

    def _record_episodes(self, infos: dict[str, Any], done: np.ndarray) -> None:
        ended = finished_episodes(infos)
        if ended is None:
            return
        episode, mask = ended
        stage_now = self.curriculum.stage if self.curriculum is not None else 0
        advanced = False
        for i in np.flatnonzero(done & mask):
            for k in EPISODE_KEYS:
                if k in episode:
                    self.episodes[k].append(float(episode[k][i]))
            if self.curriculum is not None:
                advanced |= self.curriculum.record(float(episode["success"][i]), int(self.episode_stage[i]))
        self.episode_stage[done] = stage_now  # the new episodes began under the range of this step
        if advanced:
            self.curriculum.apply(self.env)
            for q in self.episodes.values():  # the statistics describe the current stage only
                q.clear()

    # ------------------------------------------------------------------ the loop
    def run(self) -> dict[str, Any]:
        """Train until ``total_steps`` (or ``max_updates`` this run); returns the run summary."""
        cfg, main = self.cfg, self.ctx.is_main
        writer = bar = None
        if main:
            from torch.utils.tensorboard import SummaryWriter

            writer = SummaryWriter(str(self.out / "tb"))
            if cfg.train.progress:
                from tqdm import tqdm

                bar = tqdm(
                    total=self.num_updates * self.frames_per_update,
                    initial=self.step,
                    unit="frame",
                    dynamic_ncols=True,
                    desc=cfg.model.variant,
                )
        if self.curriculum is not None:
            self.curriculum.apply(self.env)
        obs, infos = self.env.reset(seed=cfg.train.seed + self.ctx.rank * RANK_SEED_STRIDE + self.update)
        missing = sorted(set(self.rollouts[0].targets) - set(infos))
        if missing:
            raise KeyError(
                f"env {cfg.env.id!r} gives no infos {missing}, which the learning aids in cfg.aids "
                "need (avsim envs give them with goal_info=True / oracle_actions=True)"
            )
        state: EnvState = (
            obs,
            infos,
            self.policy.initial_hidden(self.num_envs, self.device),
            torch.ones(self.num_envs, device=self.device),
        )
        start_step, t_start = self.step, time.perf_counter()
        sync = all_reduce_gradients if self.ctx.enabled else None
        stop_at = (
            self.num_updates
            if cfg.train.max_updates <= 0
            else min(self.num_updates, self.update + cfg.train.max_updates)
        )
        stats: dict[str, float] = {}
        self.policy.eval()
        pending: concurrent.futures.Future | None = None
        first_update_at: float | None = None  # wall clock, s since the epoch (benchmarks/second_start.py)
        slot = 0  # the rollout the next update trains on
        ready = self._collect(self.policy, self.rollouts[slot], state)  # the first rollout, on-policy
        try:
            while self.update < stop_at:
                # --- annealing (linear in the update index, so a resumed run continues the schedule)
                frac = 1.0 - self.update / self.num_updates
                self.lr = cfg.ppo.lr * frac if cfg.ppo.linear_lr_decay else cfg.ppo.lr
                clip = cfg.ppo.clip_coef * frac if cfg.ppo.linear_clip_decay else cfg.ppo.clip_coef
                for group in self.optimizer.param_groups:
                    group["lr"] = self.lr
                # --- rollout (ready: collected before this update), GAE
                ro = self.rollouts[slot]
                state, next_value = ready
                last_update = self.update + 1 >= stop_at
                if self.actor is not None and not last_update:  # the next rollout, during this update
                    pending = self._collect_in_background(self.rollouts[1 - slot], state)
                tic = time.perf_counter()
                if first_update_at is None:
                    first_update_at = time.time()
                advantages, returns = compute_gae(
                    rewards=ro.rewards,
                    values=ro.values,
                    dones=ro.dones,
                    next_value=next_value,
                    gamma=cfg.ppo.gamma,
                    gae_lambda=cfg.ppo.gae_lambda,
                )
                # --- PPO update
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
                    sync_gradients=sync,
                    generator=self.update_rng,
                )
                stats["explained_variance"] = explained_variance(ro.values.flatten(), returns.flatten())
                self.timing["update"] += time.perf_counter() - tic
                self.policy.eval()
                if pending is not None:
                    ready, pending = pending.result(), None
                    slot = 1 - slot
                elif not last_update:
                    ready = self._collect(self.policy, ro, state)
                self.update += 1
                self.step += self.frames_per_update
                # --- logging and checkpoints (plumbing)
                elapsed = time.perf_counter() - t_start
                fps = (self.step - start_step) / max(elapsed, 1e-9)
                metrics = {k: float(np.mean(v)) for k, v in self.episodes.items() if v}
                if main:
                    self._log(writer, bar, stats, metrics, fps, elapsed, clip)
                    if self.update % cfg.train.checkpoint_interval == 0:
                        self.save()
        except KeyboardInterrupt:
            if main:
                self.save()
                print(f"\ninterrupted: checkpoint at step {self.step} in {self.out / CHECKPOINT_NAME}")
            raise
        finally:
            if pending is not None:  # an interrupted run: let the collector finish its steps
                pending.result()
            if self.pool is not None:
                self.pool.shutdown()
            if bar is not None:
                bar.close()
            if writer is not None:
                writer.close()
        self.save()
        elapsed = time.perf_counter() - t_start
        summary: dict[str, Any] = {
            "variant": cfg.model.variant,
            "parameters": count_parameters(self.policy),
            "step": self.step,
            "update": self.update,
            "num_updates": self.num_updates,
            "lr": self.lr,
            "fps": (self.step - start_step) / max(elapsed, 1e-9),
            "time_split": {k: v / max(elapsed, 1e-9) for k, v in self.timing.items()},
            "env_time_share": self.timing["env"] / max(elapsed, 1e-9),
            "curriculum_stage": None if self.curriculum is None else self.curriculum.stage,
            "world_size": self.ctx.world_size,
            "first_update_at": first_update_at,
            "episodes": {k: float(np.mean(v)) for k, v in self.episodes.items() if v},
            "losses": stats,
            "config": cfg.to_dict(),
        }
        if self.ctx.enabled:
            summary["parameter_digests"] = parameter_digests(self.policy)
        if main:
            (self.out / "summary.json").write_text(json.dumps(summary, indent=2))
        self.env.close()
        return summary

    def _log(
        self,
        writer,
        bar,
        stats: dict[str, float],
        metrics: dict[str, float],
        fps: float,
        elapsed: float,
        clip: float,
    ) -> None:
        if self.update % self.cfg.train.log_interval == 0:
            for k, v in stats.items():
                writer.add_scalar(f"losses/{k}", v, self.step)
            for k, v in metrics.items():
                writer.add_scalar(f"metrics/{k}", v, self.step)
            writer.add_scalar("metrics/window_episodes", len(self.episodes["success"]), self.step)
            writer.add_scalar("charts/fps", fps, self.step)
            writer.add_scalar("charts/lr", self.lr, self.step)
            writer.add_scalar("charts/clip", clip, self.step)
            for part, seconds in self.timing.items():
                writer.add_scalar(f"charts/{part}_time_share", seconds / max(elapsed, 1e-9), self.step)
            if self.curriculum is not None:
                writer.add_scalar("charts/curriculum_stage", self.curriculum.stage, self.step)
        if bar is not None:
            bar.update(self.frames_per_update)
            postfix = {  # tqdm shows the frame rate itself; the banner explains these keys
                "R": f"{metrics.get('r', float('nan')):.2f}",
                "SR": f"{metrics.get('success', float('nan')):.2f}",
                "SPL": f"{metrics.get('spl', float('nan')):.2f}",
            }
            if self.curriculum is not None:
                postfix["stage"] = f"{self.curriculum.stage}/{len(self.curriculum.max_distances_m)}"
            bar.set_postfix(postfix, refresh=False)
