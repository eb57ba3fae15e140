"""Test-only fake of the avsim AudioGoal vector env: pure numpy, same spaces, a tiny learnable grid task.

The agent lives on an open ``grid × grid`` lattice (``spacing_m`` apart, no obstacles, geodesic =
Manhattan distance) with four headings; the goal is a random node. Rewards, actions, episode metrics,
``_key`` info masks and the NEXT_STEP / SAME_STEP autoreset semantics follow DESIGN.md §4 and §7.
Observations are cheap but informative:

- ``spectrogram``: the lower half of the frequency bins carries the left/right ear levels
  ``level·(1 ± sin θ)/2``, the upper half ``level·(1 + cos θ)/2`` in both ears (front/back), with
  ``level = 1/(1 + d)``, θ the goal's angle in the agent frame (positive = left), d in metres.
- ``depth``: the free distance ahead (to the lattice border), in metres / 10, as a constant image.
- ``rgb``: a colour per heading.  ``pointgoal``: (d, θ).

Registered as ``dmtf_fakes:FakeAudioGoal-v0`` (``gymnasium.make_vec`` imports this module).
"""

from __future__ import annotations

import importlib.util
import sys
from pathlib import Path

import gymnasium
import numpy as np
from gymnasium import spaces
from gymnasium.vector import AutoresetMode, VectorEnv

if importlib.util.find_spec("dmtf") is None:  # not installed with maturin develop: use the source tree
    sys.path.insert(0, str(Path(__file__).resolve().parents[1] / "python"))

REPO = Path(__file__).resolve().parents[1]
"""Repository root."""

HEADINGS = np.array([[0, -1], [-1, 0], [0, 1], [1, 0]])  # (dx, dz) for yaw 0, 90, 180, 270 degrees


def _mode(value) -> AutoresetMode:
    if isinstance(value, AutoresetMode):
        return value
    key = str(value).replace("_", "").lower()
    return {"nextstep": AutoresetMode.NEXT_STEP, "samestep": AutoresetMode.SAME_STEP,
            "disabled": AutoresetMode.DISABLED}[key]


class FakeAudioGoalVectorEnv(VectorEnv):
    """N fake AudioGoal envs stepped together (see the module docstring)."""

    def __init__(self, num_envs: int = 2, sensors=("depth", "spectrogram"), sample_rate: int = 16000,
                 width: int = 128, height: int = 128, seed: int | None = None, oracle_actions: bool = False,
                 autoreset_mode="next_step", grid: int = 4, max_steps: int = 20, spacing_m: float = 0.5,
                 split: str = "train", **_ignored) -> None:
        self.num_envs, self.grid, self.max_steps, self.spacing = num_envs, grid, max_steps, spacing_m
        self.sensors, self.oracle = tuple(sensors), oracle_actions
        self.autoreset_mode = _mode(autoreset_mode)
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
        self._pending = np.zeros(num_envs, bool)

    # ------------------------------------------------------------------ task helpers
    def _reset_env(self, i: int) -> None:
        while True:
            self.pos[i] = self._rng.integers(0, self.grid, 2)
            self.goal[i] = self._rng.integers(0, self.grid, 2)
            if np.abs(self.pos[i] - self.goal[i]).sum() > 0:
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
        out = {k: np.zeros((self.num_envs, *s.shape), s.dtype) for k, s in self.single_observation_space.items()}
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

    def _infos(self, episode_rows: dict[int, dict[str, float]]) -> dict:
        infos: dict = {}
        if self.oracle:
            infos["oracle_action"] = np.array([self._oracle_action(i) for i in range(self.num_envs)])
            infos["_oracle_action"] = np.ones(self.num_envs, bool)
        if episode_rows:
            keys = ("r", "l", "success", "spl", "sna", "distance_to_goal", "num_actions", "collisions")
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
        self._pending[:] = False
        return self._obs(), self._infos({})

    def step(self, actions):
        actions = np.asarray(actions).reshape(self.num_envs)
        if ((actions < 0) | (actions > 3)).any():
            raise ValueError(f"actions must be in 0..3, got {actions}")
        reward = np.zeros(self.num_envs, np.float32)
        term = np.zeros(self.num_envs, bool)
        trunc = np.zeros(self.num_envs, bool)
        rows: dict[int, dict[str, float]] = {}
        for i in range(self.num_envs):
            if self._pending[i]:  # NEXT_STEP: this call only resets env i
                self._reset_env(i)
                self._pending[i] = False
                continue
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
                rows[i] = {"r": self.ret[i], "l": self.steps[i], "success": s,
                           "spl": s * self.shortest[i] / max(self.walked[i], self.shortest[i]),
                           "sna": s * self.oracle_len[i] / max(self.oracle_len[i], self.steps[i]),
                           "distance_to_goal": self._dist(i), "num_actions": self.steps[i],
                           "collisions": self.collisions[i]}
        done = term | trunc
        final_obs = None
        if self.autoreset_mode == AutoresetMode.SAME_STEP and done.any():
            final_obs = self._obs()
            for i in np.flatnonzero(done):
                self._reset_env(i)
        elif self.autoreset_mode == AutoresetMode.NEXT_STEP:
            self._pending |= done
        obs = self._obs()
        infos = self._infos(rows)
        if final_obs is not None:
            infos["final_obs"], infos["_final_obs"] = final_obs, done.copy()
        return obs, reward, term, trunc, infos


gymnasium.register("FakeAudioGoal-v0", vector_entry_point="dmtf_fakes:FakeAudioGoalVectorEnv")
FAKE_ENV_ID = "dmtf_fakes:FakeAudioGoal-v0"
"""The id to put in ``env.id`` (gymnasium imports this module on ``make_vec``)."""
