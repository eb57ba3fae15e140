"""Test-only fake of the avsim AudioGoal vector env: pure numpy, same spaces, a tiny learnable grid task.

The agent lives on an open ``grid × grid`` lattice (``spacing_m`` apart, no obstacles, geodesic =
Manhattan distance) with four headings; the goal is a random node. Rewards, actions, episode metrics,
``_key`` info masks and Gymnasium's SAME_STEP autoreset (``final_obs`` / ``final_info``) follow
avsim's vector env; ``goal_info=True`` adds ``infos["goal_vector"]`` and ``set_distance_range``
bounds the start–goal distance of new episodes, as avsim's do.
Observations are cheap but informative:

- ``spectrogram``: the lower half of the frequency bins carries the left/right ear levels
  ``level·(1 ± sin θ)/2``, the upper half ``level·(1 + cos θ)/2`` in both ears (front/back), with
  ``level = 1/(1 + d)``, θ the goal's angle in the agent frame (positive = left), d in metres.
- ``depth``: the free distance ahead (to the lattice border), in metres / 10, as a constant image.
- ``rgb``: a colour per heading.  ``pointgoal``: (d, θ).

Registered as ``dmtf_fakes:FakeAudioGoal-v0`` (``gymnasium.make_vec`` imports this module).
"""

from __future__ import annotations

import os
from pathlib import Path

import gymnasium
import numpy as np
from gymnasium import spaces
from gymnasium.vector import AutoresetMode, VectorEnv

REPO = Path(__file__).resolve().parents[2]
"""Repository root."""


def child_pythonpath() -> str:
    """``PYTHONPATH`` for a child ``python -m dmtf.train``: the source tree and this folder (pytest's
    ``pythonpath`` setting reaches this process only), then the caller's own."""
    paths = [str(REPO / "python"), str(Path(__file__).resolve().parent), os.environ.get("PYTHONPATH", "")]
    return os.pathsep.join(p for p in paths if p)


HEADINGS = np.array([[0, -1], [-1, 0], [0, 1], [1, 0]])  # (dx, dz) for yaw 0, 90, 180, 270 degrees


class FakeAudioGoalVectorEnv(VectorEnv):
    """N fake AudioGoal envs stepped together (see the module docstring)."""

    def __init__(
        self,
        num_envs: int = 2,
        sensors=("depth", "spectrogram"),
        sample_rate: int = 16000,
        width: int = 128,
        height: int = 128,
        seed: int | None = None,
        oracle_actions: bool = False,
        goal_info: bool = False,
        autoreset_mode="same_step",
        grid: int = 3,
        max_steps: int = 20,
        spacing_m: float = 0.5,
        split: str = "train",
        **_ignored,
    ) -> None:
        self.num_envs, self.grid, self.max_steps, self.spacing = num_envs, grid, max_steps, spacing_m
        self.sensors, self.oracle, self.goal_info = tuple(sensors), oracle_actions, goal_info
        if str(autoreset_mode).replace("_", "").lower() not in ("samestep", "autoresetmode.samestep"):
            raise ValueError(f"the fake env only autoresets in SAME_STEP mode, got {autoreset_mode!r}")
        self.autoreset_mode = AutoresetMode.SAME_STEP
        self.distance_range: tuple[float, float] | None = None
        self.metadata = {"autoreset_mode": self.autoreset_mode, "render_modes": []}
        t = 26 if sample_rate == 16000 else 69
        all_spaces = {
            "depth": spaces.Box(0.0, 1.0, (height, width, 1), np.float32),
            "rgb": spaces.Box(0, 255, (height, width, 3), np.uint8),
            "spectrogram": spaces.Box(0.0, np.inf, (65, t, 2), np.float32),
            "pointgoal": spaces.Box(-np.inf, np.inf, (2,), np.float32),
        }
        self.single_observation_space = spaces.Dict({k: all_spaces[k] for k in self.sensors})
        self.single_action_space = spaces.Discrete(4)
        self.observation_space = gymnasium.vector.utils.batch_space(self.single_observation_space, num_envs)
        self.action_space = gymnasium.vector.utils.batch_space(self.single_action_space, num_envs)
        base = {"train": 0, "val": 10_000, "test": 20_000}.get(split, 0)
        self._rng = np.random.default_rng(None if seed is None else seed + base)
        self.pos = np.zeros((num_envs, 2), np.int64)
        self.head = np.zeros(num_envs, np.int64)
        self.goal = np.zeros((num_envs, 2), np.int64)
        self.steps = np.zeros(num_envs, np.int64)
        self.ret = np.zeros(num_envs)
        self.walked = np.zeros(num_envs)
        self.collisions = np.zeros(num_envs, np.int64)
        self.shortest = np.zeros(num_envs)
        self.oracle_len = np.zeros(num_envs, np.int64)

    # ------------------------------------------------------------------ task helpers
    def set_distance_range(self, min_m: float | None = None, max_m: float | None = None) -> None:
        """New episodes start min_m–max_m metres (Manhattan) from the goal; no arguments: anywhere."""
        self.distance_range = None if min_m is None else (float(min_m), float(max_m))

    def _reset_env(self, i: int) -> None:
        lo, hi = self.distance_range or (1e-6, np.inf)
        for _ in range(1000):
            self.pos[i] = self._rng.integers(0, self.grid, 2)
            self.goal[i] = self._rng.integers(0, self.grid, 2)
            if lo <= self._dist(i) <= hi:
                break
        self.head[i] = self._rng.integers(0, 4)
        self.steps[i] = 0
        self.ret[i] = self.walked[i] = 0.0
        self.collisions[i] = 0
        self.shortest[i] = self._dist(i)
        self.oracle_len[i] = self._oracle_length(i)

    def _dist(self, i: int) -> float:
        return float(np.abs(self.pos[i] - self.goal[i]).sum()) * self.spacing

    def _angle(self, i: int) -> float:
        dx, dz = (self.goal[i] - self.pos[i]).astype(float)
        fx, fz = HEADINGS[self.head[i]]
        forward = dx * fx + dz * fz
        left = dx * fz - dz * fx  # left of heading (fx, fz) is (fz, -fx)
        return float(np.arctan2(left, forward))

    def _oracle_action(self, i: int) -> int:
        if (self.pos[i] == self.goal[i]).all():
            return 0
        ahead = self.pos[i] + HEADINGS[self.head[i]]
        if np.abs(ahead - self.goal[i]).sum() < np.abs(self.pos[i] - self.goal[i]).sum():
            return 1
        return 2 if self._angle(i) > 0 else 3

    def _oracle_length(self, i: int) -> int:
        saved = self.pos[i].copy(), int(self.head[i])
        n = 0
        while True:
            a = self._oracle_action(i)
            n += 1
            if a == 0:
                break
            self._move(i, a)
        self.pos[i], self.head[i] = saved
        return n

    def _move(self, i: int, action: int) -> bool:
        """Apply a non-STOP action; returns True on a collision."""
        if action == 2:
            self.head[i] = (self.head[i] + 1) % 4
        elif action == 3:
            self.head[i] = (self.head[i] - 1) % 4
        elif action == 1:
            ahead = self.pos[i] + HEADINGS[self.head[i]]
            if ((ahead < 0) | (ahead >= self.grid)).any():
                return True
            self.pos[i] = ahead
        return False

    def _obs(self) -> dict[str, np.ndarray]:
        out = {
            k: np.zeros((self.num_envs, *s.shape), s.dtype) for k, s in self.single_observation_space.items()
        }
        for i in range(self.num_envs):
            d, th = self._dist(i), self._angle(i)
            if "spectrogram" in out:
                level = 1.0 / (1.0 + d)
                out["spectrogram"][i, :32, :, 0] = level * (1 + np.sin(th)) / 2
                out["spectrogram"][i, :32, :, 1] = level * (1 - np.sin(th)) / 2
                out["spectrogram"][i, 32:, :, :] = level * (1 + np.cos(th)) / 2
            if "depth" in out:
                fx, fz = HEADINGS[self.head[i]]
                px, pz = self.pos[i]
                free = {(0, -1): pz, (-1, 0): px, (0, 1): self.grid - 1 - pz, (1, 0): self.grid - 1 - px}
                out["depth"][i] = min(free[(int(fx), int(fz))] * self.spacing, 10.0) / 10.0
            if "rgb" in out:
                out["rgb"][i] = np.array([60 * self.head[i], 100, 200 - 50 * self.head[i]], np.uint8)
            if "pointgoal" in out:
                out["pointgoal"][i] = (d, th)
        return out

    def _state_infos(self) -> dict:
        infos: dict = {}
        if self.oracle:
            infos["oracle_action"] = np.array([self._oracle_action(i) for i in range(self.num_envs)])
            infos["_oracle_action"] = np.ones(self.num_envs, bool)
            # the fake's success rule: STOP on the goal cell
            infos["goal_reached"] = np.array(
                [(self.pos[i] == self.goal[i]).all() for i in range(self.num_envs)]
            )
            infos["_goal_reached"] = np.ones(self.num_envs, bool)
        if self.goal_info:
            infos["goal_vector"] = np.array(
                [(self._dist(i), self._angle(i)) for i in range(self.num_envs)], np.float32
            )
            infos["_goal_vector"] = np.ones(self.num_envs, bool)
        return infos

    def _infos(self, episode_rows: dict[int, dict[str, float]]) -> dict:
        infos = self._state_infos()
        if episode_rows:
            keys = next(iter(episode_rows.values())).keys()  # the statistics step() reports
            ep = {k: np.zeros(self.num_envs) for k in keys}
            mask = np.zeros(self.num_envs, bool)
            for i, row in episode_rows.items():
                mask[i] = True
                for k in keys:
                    ep[k][i] = row[k]
            infos["episode"], infos["_episode"] = ep, mask
        return infos

    @property
    def positions(self) -> np.ndarray:
        """Agent positions (N, 3) in metres (y = 0)."""
        p = self.pos.astype(np.float32) * self.spacing
        return np.stack([p[:, 0], np.zeros(self.num_envs, np.float32), p[:, 1]], axis=1)

    @property
    def goal_positions(self) -> np.ndarray:
        """Goal (sound source) positions (N, 3) in metres (y = 0)."""
        p = self.goal.astype(np.float32) * self.spacing
        return np.stack([p[:, 0], np.zeros(self.num_envs, np.float32), p[:, 1]], axis=1)

    # ------------------------------------------------------------------ gymnasium API
    def reset(self, *, seed=None, options=None):
        if seed is not None:
            self._rng = np.random.default_rng(seed)
        for i in range(self.num_envs):
            self._reset_env(i)
        return self._obs(), self._state_infos()

    def step(self, actions):
        actions = np.asarray(actions).reshape(self.num_envs)
        if ((actions < 0) | (actions > 3)).any():
            raise ValueError(f"actions must be in 0..3, got {actions}")
        reward = np.zeros(self.num_envs, np.float32)
        term = np.zeros(self.num_envs, bool)
        trunc = np.zeros(self.num_envs, bool)
        rows: dict[int, dict[str, float]] = {}
        for i in range(self.num_envs):
            before = self._dist(i)
            a = int(actions[i])
            self.steps[i] += 1
            success = False
            if a == 0:
                success = before == 0.0
                term[i] = True
            else:
                moved_from = self.pos[i].copy()
                self.collisions[i] += self._move(i, a)
                self.walked[i] += float(np.abs(self.pos[i] - moved_from).sum()) * self.spacing
            r = -0.01 + (before - self._dist(i)) + (10.0 if success else 0.0)
            reward[i] = r
            self.ret[i] += r
            trunc[i] = not term[i] and self.steps[i] >= self.max_steps
            if term[i] or trunc[i]:
                s = float(success)
                rows[i] = {
                    "r": self.ret[i],
                    "l": self.steps[i],
                    "success": s,
                    "spl": s * self.shortest[i] / max(self.walked[i], self.shortest[i]),
                    "sna": s * self.oracle_len[i] / max(self.oracle_len[i], self.steps[i]),
                    "distance_to_goal": self._dist(i),
                    "num_actions": self.steps[i],
                    "collisions": self.collisions[i],
                }
        done = term | trunc
        if not done.any():
            return self._obs(), reward, term, trunc, self._state_infos()
        # SAME_STEP, as avsim: the last observation and info of a finished episode go to final_*,
        # the top level describes the new episode's first step.
        last, final_info = self._obs(), self._infos(rows)
        final_obs = np.full(self.num_envs, None, dtype=object)
        for i in np.flatnonzero(done):
            final_obs[i] = {k: v[i] for k, v in last.items()}
            self._reset_env(i)
        infos = self._state_infos()
        infos["final_obs"], infos["_final_obs"] = final_obs, done.copy()
        infos["final_info"], infos["_final_info"] = final_info, done.copy()
        return self._obs(), reward, term, trunc, infos


class ScriptedVectorEnv(VectorEnv):
    """Two envs observing only ``pointgoal`` (step-dependent values), constant reward
    :attr:`REWARD`; at step 1 env 0 is truncated and env 1 terminates (SAME_STEP autoreset)."""

    REWARD = 0.25

    def __init__(self, num_envs: int = 2, **_ignored) -> None:
        self.num_envs, self.t = 2, 0
        self.autoreset_mode = AutoresetMode.SAME_STEP
        self.metadata = {"autoreset_mode": self.autoreset_mode, "render_modes": []}
        self.single_observation_space = spaces.Dict(
            {"pointgoal": spaces.Box(-np.inf, np.inf, (2,), np.float32)}
        )
        self.single_action_space = spaces.Discrete(4)
        self.observation_space = gymnasium.vector.utils.batch_space(self.single_observation_space, 2)
        self.action_space = gymnasium.vector.utils.batch_space(self.single_action_space, 2)
        self.final_obs: dict[str, np.ndarray] = {}

    def _obs(self, shift: float = 0.0) -> dict[str, np.ndarray]:
        return {
            "pointgoal": np.array([[1.0 + self.t + shift, 0.5], [2.0, -0.3 * self.t - shift]], np.float32)
        }

    def reset(self, *, seed=None, options=None):
        self.t = 0
        return self._obs(), {}

    def step(self, actions):
        self.t += 1
        reward = np.full(2, self.REWARD)
        term, trunc = np.zeros(2, bool), np.zeros(2, bool)
        if self.t != 2:
            return self._obs(), reward, term, trunc, {}
        trunc[0], term[1] = True, True
        last = self._obs(shift=0.5)
        self.final_obs = {"pointgoal": last["pointgoal"].copy()}
        final_obs = np.array([{"pointgoal": last["pointgoal"][i]} for i in range(2)], dtype=object)
        done = np.ones(2, bool)
        episode = {"r": np.full(2, 2 * self.REWARD), "l": np.full(2, 2.0)}  # learners read what is given
        infos = {
            "final_obs": final_obs,
            "_final_obs": done,
            "final_info": {"episode": episode, "_episode": done},
            "_final_info": done,
        }
        return self._obs(), reward, term, trunc, infos


def scripted_trainer(*, num_steps: int, gamma: float, gae_lambda: float, overrides: tuple[str, ...] = ()):
    """A :class:`Trainer` (tiny DMTF on ``pointgoal``) over :class:`ScriptedVectorEnv`, its env, and
    ``value_of(which, env=0)``: V of env 0's final observation (``"final"``) or of the observation
    after the rollout (``"next"``), recomputed by replaying the stored observations."""
    import torch

    from dmtf import config as C
    from dmtf.trainer import Trainer

    cfg = C.preset("cpu-default")
    C.apply_overrides(
        cfg,
        [
            "env.id=dmtf_fakes:ScriptedAudioGoal-v0",
            "env.sensors=pointgoal",
            "env.num_envs=2",
            f"ppo.num_steps={num_steps}",
            "ppo.sequence_length=0",
            "ppo.num_minibatches=1",
            "aids.goal_head_coef=0",  # the scripted env has no goal ground truth
            "aids.curriculum=",
            f"ppo.gamma={gamma}",
            f"ppo.gae_lambda={gae_lambda}",
            "train.progress=false",
            "train.torch_threads=1",
            "train.out=/tmp/dmtf-scripted",
            *overrides,
        ],
    )
    trainer = Trainer(C.validate(cfg))
    env = trainer.env.unwrapped if hasattr(trainer.env, "unwrapped") else trainer.env

    def value_of(which: str, i: int = 0) -> float:
        policy, ro = trainer.policy, trainer.collector.rollouts[0]
        with torch.no_grad():
            h = policy.initial_hidden(2)
            for t in range(ro.num_steps):
                if which == "final" and t == 2:
                    break
                _, h = policy._step({"pointgoal": ro.obs["pointgoal"][t]}, h, ro.episode_starts[t])
            if which == "final":
                obs, starts = torch.from_numpy(env.final_obs["pointgoal"]), torch.zeros(2)
            else:
                obs, starts = torch.from_numpy(env._obs()["pointgoal"]), ro.dones[-1]
            return float(policy.get_value({"pointgoal": obs}, h, starts)[i])

    return trainer, env, value_of


gymnasium.register("FakeAudioGoal-v0", vector_entry_point="dmtf_fakes:FakeAudioGoalVectorEnv")
gymnasium.register("ScriptedAudioGoal-v0", vector_entry_point="dmtf_fakes:ScriptedVectorEnv")
FAKE_ENV_ID = "dmtf_fakes:FakeAudioGoal-v0"
"""The id to put in ``env.id`` (gymnasium imports this module on ``make_vec``)."""
