"""Agents for evaluation: baselines (random, forward-only, goal follower, oracle) and a trained policy.

Every agent maps a batch of observations to actions: ``act(obs, infos, starts) -> (N,) int array``,
where ``starts[i]`` is True when ``obs[i]`` is the first observation of an episode.
"""

from __future__ import annotations

import math

import numpy as np
import torch

from dmtf.models.policy import ActorCritic

STOP, FORWARD, LEFT, RIGHT = 0, 1, 2, 3


def obs_to_torch(obs: dict[str, np.ndarray], device: torch.device | str) -> dict[str, torch.Tensor]:
    """Batched numpy observations → tensors on ``device`` (dtypes kept; uint8 RGB stays uint8)."""
    return {k: torch.as_tensor(np.asarray(v)).to(device, non_blocking=True) for k, v in obs.items()}


class RandomAgent:
    """Uniformly random actions (seeded)."""

    needs_oracle = False

    def __init__(self, seed: int = 0) -> None:
        self.rng = np.random.default_rng(seed)

    def act(self, obs: dict[str, np.ndarray], infos: dict, starts: np.ndarray) -> np.ndarray:
        return self.rng.integers(0, 4, len(starts))


class ForwardAgent:
    """Always MOVE_FORWARD (never calls STOP; episodes end by truncation)."""

    needs_oracle = False

    def act(self, obs: dict[str, np.ndarray], infos: dict, starts: np.ndarray) -> np.ndarray:
        return np.full(len(starts), FORWARD)


class GoalFollowerAgent:
    """Turn towards the goal, walk, and STOP when close.

    With ``pointgoal`` (AudioPointGoal; polar (distance m, angle rad), angle positive to the left):
    STOP when distance < ``stop_radius_m``; turn left if angle > 45°, right if < −45° (ties at exactly
    45° go forward, so float32 rounding cannot make it spin); else forward.
    Without it, the spectrogram's interaural level difference (left − right log energy, channel 0 the
    left ear) steers: turn towards the louder ear when |ILD| > ``ild_threshold``, else forward; STOP
    when the mean level exceeds ``stop_level`` (0 disables). The default 0.75 was read off the heard
    telephone at 16 kHz in val scenes: on the goal node the mean log-spectrogram level has its 5th
    percentile at 0.74, half a metre away its median at 0.43. ILD cannot tell front from back and
    walls are not avoided: this is a weak, sensor-honest baseline, not a planner.
    """

    needs_oracle = False

    def __init__(
        self, stop_radius_m: float = 0.25, ild_threshold: float = 0.05, stop_level: float = 0.75
    ) -> None:
        self.stop_radius_m, self.ild_threshold, self.stop_level = stop_radius_m, ild_threshold, stop_level

    def act(self, obs: dict[str, np.ndarray], infos: dict, starts: np.ndarray) -> np.ndarray:
        n = len(starts)
        actions = np.full(n, FORWARD)
        if "pointgoal" in obs:
            dist, angle = np.asarray(obs["pointgoal"], np.float64).T
            turn = math.pi / 4 + 1e-2  # a goal exactly on a diagonal (45°, ±float32 rounding) → forward
            actions[angle > turn] = LEFT
            actions[angle < -turn] = RIGHT
            actions[dist < self.stop_radius_m] = STOP
            return actions
        if "spectrogram" in obs:
            spec = np.asarray(obs["spectrogram"], np.float64)
            left, right = spec[..., 0].mean(axis=(1, 2)), spec[..., 1].mean(axis=(1, 2))
            ild = left - right
            actions[ild > self.ild_threshold] = LEFT
            actions[ild < -self.ild_threshold] = RIGHT
            if self.stop_level > 0:
                actions[(left + right) / 2 > self.stop_level] = STOP
        return actions


class OracleAgent:
    """The env's shortest-path action ``infos["oracle_action"]`` (make the env with oracle_actions=True)."""

    needs_oracle = True

    def act(self, obs: dict[str, np.ndarray], infos: dict, starts: np.ndarray) -> np.ndarray:
        if "oracle_action" not in infos:
            raise RuntimeError(
                "the oracle agent needs infos['oracle_action']: make the env with oracle_actions=True"
            )
        return np.asarray(infos["oracle_action"], np.int64).reshape(len(starts))


class PolicyAgent:
    """A trained :class:`ActorCritic`, carrying its GRU state across steps.

    Actions are sampled from the policy, seeded by ``seed``, as habitat-baselines and SoundSpaces
    evaluate (``deterministic=False``); ``deterministic=True`` takes the argmax instead, which early in
    training often repeats one action (STOP on the first step, or a wall) forever.
    """

    needs_oracle = False

    def __init__(
        self, policy: ActorCritic, device: torch.device, deterministic: bool = False, seed: int = 0
    ) -> None:
        self.policy, self.device, self.deterministic = policy.eval(), device, deterministic
        self.generator = torch.Generator(device=device).manual_seed(seed)
        self.hidden: torch.Tensor | None = None

    def act(self, obs: dict[str, np.ndarray], infos: dict, starts: np.ndarray) -> np.ndarray:
        n = len(starts)
        if self.hidden is None or self.hidden.shape[1] != n:
            self.hidden = self.policy.initial_hidden(n, self.device)
        episode_starts = torch.as_tensor(np.asarray(starts, bool), dtype=torch.float32, device=self.device)
        action, _, _, self.hidden = self.policy.act(
            obs_to_torch(obs, self.device), self.hidden, episode_starts, self.deterministic, self.generator
        )
        return action.cpu().numpy()


BASELINES = {
    "random": RandomAgent,
    "forward": ForwardAgent,
    "goal-follower": GoalFollowerAgent,
    "oracle": OracleAgent,
}
"""Baseline agents by name."""


def make_baseline(name: str, seed: int = 0):
    """A baseline agent by name; unknown names raise ValueError listing the valid ones."""
    if name not in BASELINES:
        raise ValueError(f"unknown agent {name!r}; valid agents: {', '.join(BASELINES)}")
    return RandomAgent(seed) if name == "random" else BASELINES[name]()
