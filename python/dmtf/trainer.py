"""The training loop: rollout → GAE → PPO update → log → checkpoint, for one process or one DD-PPO rank.

Reading order follows CleanRL's ``ppo.py``: set-up (seeding, env, policy, optimizer, storage), then per
update: anneal lr and clip range, collect ``num_steps`` steps from every env (SAME_STEP autoreset, see
:mod:`dmtf.rollout`), bootstrap, GAE, ``epochs`` × minibatches of recurrent PPO, logging, checkpoints.
"""

from __future__ import annotations

import json
import math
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
from dmtf.distributed import DistContext, all_reduce_gradients, broadcast_parameters, parameter_digests
from dmtf.envs import RANK_SEED_STRIDE, finished_episodes, make_vector_env, require_autoreset
from dmtf.models import build_policy, count_parameters
from dmtf.models.encoders import ObsSpec
from dmtf.ppo import amp_context, explained_variance, ppo_update
from dmtf.rollout import RolloutStorage, compute_gae, obs_to_torch

CHECKPOINT_NAME = "checkpoint.pt"
"""File name of the (latest) checkpoint inside the output directory."""
EPISODE_KEYS = ("r", "l", "success", "spl", "sna", "distance_to_goal", "collisions")


def resolve_device(name: str) -> torch.device:
    """``auto`` → CUDA when available, else CPU; ``cuda`` without a GPU raises RuntimeError."""
    if name == "cuda" and not torch.cuda.is_available():
        raise RuntimeError("train.device is 'cuda' but torch sees no CUDA device")
    return torch.device("cuda" if name == "cuda" or (name == "auto" and torch.cuda.is_available()) else "cpu")


def ensure_writable(out: Path) -> None:
    """Create ``out`` and prove it writable (raises OSError naming it) before any training work."""
    try:
        out.mkdir(parents=True, exist_ok=True)
        probe = out / ".write-probe"
        probe.write_bytes(b"ok")
        probe.unlink()
    except OSError as exc:
        raise OSError(f"output directory {str(out)!r} is not writable: {exc.strerror or exc}") from None


def _final_obs_batch(final_obs: Any, current: dict[str, np.ndarray]) -> dict[str, np.ndarray]:
    """``infos["final_obs"]`` as a batched dict (it may come batched or as per-env entries)."""
    if isinstance(final_obs, dict):
        return {k: np.asarray(final_obs[k]) for k in current}
    out = {k: np.array(v, copy=True) for k, v in current.items()}
    for i, item in enumerate(final_obs):
        if isinstance(item, dict):
            for k in out:
                out[k][i] = item[k]
    return out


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
        # --- env and policy
        self.env = make_vector_env(cfg, rank=self.ctx.rank)
        self.autoreset = require_autoreset(self.env)  # same_step preferred; next_step handled by masking
        self.num_envs = self.env.num_envs
        space = self.env.single_observation_space
        self.spec = ObsSpec.from_space(space, tuple(cfg.env.sensors), cfg.env.sample_rate)
        self.policy = build_policy(cfg.model.variant, self.spec, cfg.model).to(self.device)
        self.optimizer = torch.optim.Adam(self.policy.parameters(), lr=cfg.ppo.lr, eps=cfg.ppo.adam_eps)
        self.scaler = (
            torch.amp.GradScaler("cuda") if self.device.type == "cuda" and cfg.ppo.amp == "fp16" else None
        )
        self.storage = RolloutStorage(
            cfg.ppo.num_steps,
            self.num_envs,
            space,
            tuple(cfg.env.sensors),
            cfg.model.hidden_size,
            self.device,
        )
        self.frames_per_update = cfg.ppo.num_steps * self.num_envs * self.ctx.world_size
        self.num_updates = max(1, math.ceil(cfg.train.total_steps / self.frames_per_update))
        self.update, self.step = 0, 0
        self.resetting = torch.zeros(
            self.num_envs, device=self.device
        )  # NEXT_STEP: 1 where the next step resets
        if resume:
            self._resume()
        elif self.ctx.enabled:
            broadcast_parameters(self.policy)
        self.episodes: dict[str, deque] = {k: deque(maxlen=100) for k in EPISODE_KEYS}
        self.lr = cfg.ppo.lr

    # ------------------------------------------------------------------ checkpoints
    def _resume(self) -> None:
        path = self.out / CHECKPOINT_NAME
        ck = load_checkpoint(path, map_location=self.device)
        want, have = self.cfg.to_dict()["model"], ck["config"].get("model", {})
        diff = sorted(k for k in set(want) | set(have) if want.get(k) != have.get(k))
        if diff:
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
        set_rng_state(ck["rng"])
        if self.ctx.rank:
            torch.manual_seed(self.cfg.train.seed + self.ctx.rank * RANK_SEED_STRIDE + self.update)

    def save(self) -> Path | None:
        """Write the checkpoint atomically (rank 0 only)."""
        if not self.ctx.is_main:
            return None
        return save_checkpoint(
            self.out / CHECKPOINT_NAME,
            state_dict=self.policy.state_dict(),
            optimizer=self.optimizer.state_dict(),
            config=self.cfg.to_dict(),
            step=self.step,
            update=self.update,
        )

    # ------------------------------------------------------------------ rollout (algorithm: data collection)
    def _collect(
        self, obs: dict[str, np.ndarray], hidden: torch.Tensor, masks: torch.Tensor
    ) -> tuple[dict[str, np.ndarray], torch.Tensor, torch.Tensor, float]:
        st, dev, amp = self.storage, self.device, self.cfg.ppo.amp
        st.hidden0.copy_(hidden)
        env_time = 0.0
        for t in range(self.cfg.ppo.num_steps):
            # Copy into the rollout storage first: avsim returns views of its buffers, which the next
            # env.step overwrites (torch.as_tensor shares that memory on CPU).
            obs_t = obs_to_torch(obs, dev)
            for key, buf in st.obs.items():
                buf[t].copy_(obs_t[key])
            obs_t = {key: buf[t] for key, buf in st.obs.items()}
            with amp_context(dev, amp):
                action, log_prob, value, new_hidden = self.policy.act(obs_t, hidden, masks)
            tic = time.perf_counter()
            next_obs, reward, terminated, truncated, infos = self.env.step(action.cpu().numpy())
            env_time += time.perf_counter() - tic
            term = torch.as_tensor(np.asarray(terminated), dtype=torch.float32, device=dev)
            trunc = torch.as_tensor(np.asarray(truncated), dtype=torch.float32, device=dev)
            final_values = torch.zeros(self.num_envs, device=dev)
            cut = trunc * (1 - term)
            if self.autoreset == "next_step":
                cut = cut * 0  # bootstrapped from the next stored value after the rollout
            if cut.any() and "final_obs" in infos:  # bootstrap V(s_T) where the time limit cut the episode
                final = obs_to_torch(_final_obs_batch(infos["final_obs"], next_obs), dev)
                with amp_context(dev, amp):
                    final_values = self.policy.get_value(final, new_hidden, torch.ones_like(cut)) * cut
            st.insert(
                t,
                obs_t,
                masks,
                action,
                log_prob,
                value,
                torch.as_tensor(np.asarray(reward), dtype=torch.float32, device=dev),
                term,
                trunc,
                final_values,
                1.0 - self.resetting,
            )
            ended = finished_episodes(infos)
            if ended is not None:
                ep, ended_mask = ended
                for i in np.flatnonzero(ended_mask):
                    for k in EPISODE_KEYS:
                        if k in ep:
                            self.episodes[k].append(float(ep[k][i]))
            obs, hidden = next_obs, new_hidden
            done = torch.clamp(term + trunc, max=1.0)
            if self.autoreset == "same_step":
                masks = 1.0 - done  # next_obs starts a new episode where done
            else:
                masks = 1.0 - self.resetting  # next_obs is a first observation only where this step reset
                self.resetting = done
        return obs, hidden, masks, env_time

    def _bootstrap_next_step(self, next_value: torch.Tensor) -> None:
        """NEXT_STEP: V(final obs) of a truncated step is the value stored at the following step."""
        st = self.storage
        following = torch.cat([st.values[1:], next_value.unsqueeze(0)], dim=0)
        st.final_values.copy_(following * st.truncated * (1.0 - st.terminated))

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
        obs, _ = self.env.reset(seed=cfg.train.seed + self.ctx.rank * RANK_SEED_STRIDE + self.update)
        hidden = self.policy.initial_hidden(self.num_envs, self.device)
        masks = torch.zeros(self.num_envs, device=self.device)
        start_step, t_start, env_total = self.step, time.perf_counter(), 0.0
        sync = all_reduce_gradients if self.ctx.enabled else None
        stop_at = (
            self.num_updates
            if cfg.train.max_updates <= 0
            else min(self.num_updates, self.update + cfg.train.max_updates)
        )
        stats: dict[str, float] = {}
        try:
            while self.update < stop_at:
                # --- annealing (linear in the update index, so a resumed run continues the schedule)
                frac = 1.0 - self.update / self.num_updates
                self.lr = cfg.ppo.lr * frac if cfg.ppo.linear_lr_decay else cfg.ppo.lr
                clip = cfg.ppo.clip_coef * frac if cfg.ppo.linear_clip_decay else cfg.ppo.clip_coef
                for group in self.optimizer.param_groups:
                    group["lr"] = self.lr
                # --- rollout, bootstrap, GAE
                self.policy.eval()
                obs, hidden, masks, env_time = self._collect(obs, hidden, masks)
                env_total += env_time
                with amp_context(self.device, cfg.ppo.amp):
                    next_value = self.policy.get_value(obs_to_torch(obs, self.device), hidden, masks)
                st = self.storage
                if self.autoreset == "next_step":
                    self._bootstrap_next_step(next_value)
                advantages, returns = compute_gae(
                    st.rewards,
                    st.values,
                    st.terminated,
                    st.truncated,
                    st.final_values,
                    next_value,
                    cfg.ppo.gamma,
                    cfg.ppo.gae_lambda,
                )
                # --- PPO update
                self.policy.train()
                stats = ppo_update(
                    self.policy,
                    self.optimizer,
                    st,
                    advantages,
                    returns,
                    cfg.ppo,
                    clip,
                    self.scaler,
                    cfg.ppo.amp,
                    sync,
                )
                keep = st.valid.flatten() > 0
                stats["explained_variance"] = explained_variance(
                    st.values.flatten()[keep], returns.flatten()[keep]
                )
                hidden = hidden.detach()
                self.update += 1
                self.step += self.frames_per_update
                # --- logging and checkpoints (plumbing)
                elapsed = time.perf_counter() - t_start
                fps = (self.step - start_step) / max(elapsed, 1e-9)
                metrics = {k: float(np.mean(v)) for k, v in self.episodes.items() if v}
                if main:
                    self._log(writer, bar, stats, metrics, fps, env_total / max(elapsed, 1e-9), clip)
                    if self.update % cfg.train.checkpoint_interval == 0:
                        self.save()
        except KeyboardInterrupt:
            if main:
                self.save()
                print(f"\ninterrupted: checkpoint at step {self.step} in {self.out / CHECKPOINT_NAME}")
            raise
        finally:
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
            "env_time_share": env_total / max(elapsed, 1e-9),
            "world_size": self.ctx.world_size,
            "episodes": {k: float(np.mean(v)) for k, v in self.episodes.items() if v},
            "losses": stats,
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
        env_share: float,
        clip: float,
    ) -> None:
        if self.update % self.cfg.train.log_interval == 0:
            for k, v in stats.items():
                writer.add_scalar(f"losses/{k}", v, self.step)
            for k, v in metrics.items():
                writer.add_scalar(f"metrics/{k}", v, self.step)
            writer.add_scalar("charts/fps", fps, self.step)
            writer.add_scalar("charts/lr", self.lr, self.step)
            writer.add_scalar("charts/clip", clip, self.step)
            writer.add_scalar("charts/env_time_share", env_share, self.step)
            writer.add_scalar("charts/learner_time_share", 1.0 - env_share, self.step)
        if bar is not None:
            bar.update(self.frames_per_update)
            bar.set_postfix(
                fps=f"{fps:.0f}",
                R=f"{metrics.get('r', float('nan')):.2f}",
                SR=f"{metrics.get('success', float('nan')):.2f}",
                SPL=f"{metrics.get('spl', float('nan')):.2f}",
                refresh=False,
            )
