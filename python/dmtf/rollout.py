"""Rollout storage (preallocated tensors indexed ``[step, env]``), GAE, and recurrent minibatches.

One autoreset path: Gymnasium's **SAME_STEP** (avsim's vector env resets in the step that ends an
episode). When env ``i`` ends at step ``t``, the observation returned by that ``step`` is already the
next episode's first, so ``dones[t, i] = 1`` cuts the return there and ``episode_starts[t + 1, i] = 1``
zeroes the GRU state before it. The episode's last observation arrives in ``infos["final_obs"]``;
where the time limit cut the episode (truncated, not terminated) its value is bootstrapped by adding
``γ·V(final_obs)`` to the step's reward, as Stable-Baselines3 does
(``OnPolicyAlgorithm.collect_rollouts``), so GAE itself only needs ``dones``.
"""

from __future__ import annotations

from collections.abc import Iterator
from dataclasses import dataclass

import numpy as np
import torch


def compute_gae(
    *,
    rewards: torch.Tensor,
    values: torch.Tensor,
    dones: torch.Tensor,
    next_value: torch.Tensor,
    gamma: float,
    gae_lambda: float,
) -> tuple[torch.Tensor, torch.Tensor]:
    """Generalised advantage estimation (Schulman et al. 2016) over one rollout.

    Args:
        rewards: (T, N) rewards, truncation bootstraps already added (see the module docstring).
        values: (T, N) V(obs_t) computed while acting.
        dones: (T, N) 1.0 where the episode ended at step t (obs_{t+1} belongs to a new episode).
        next_value: (N,) V(obs_T), the observation after the last step.
        gamma: discount γ.
        gae_lambda: GAE λ.

    Returns:
        (advantages (T, N), returns = advantages + values (T, N)), where
        δ_t = r_t + γ·(1 − done_t)·V_{t+1} − V_t and A_t = δ_t + γλ·(1 − done_t)·A_{t+1}.
    """
    steps = rewards.shape[0]
    advantages = torch.zeros_like(rewards)
    running = torch.zeros_like(next_value)
    for t in reversed(range(steps)):
        following = next_value if t == steps - 1 else values[t + 1]
        carry = 1.0 - dones[t]
        delta = rewards[t] + gamma * carry * following - values[t]
        running = delta + gamma * gae_lambda * carry * running
        advantages[t] = running
    return advantages, advantages + values


@dataclass
class Minibatch:
    """Whole sequences of ``L`` steps for ``B`` sequences (time first), for one PPO gradient step."""

    obs: dict[str, torch.Tensor]
    """Observations (L, B, ...)."""
    episode_starts: torch.Tensor
    """(L, B) 1.0 where the observation starts an episode (the GRU state is zeroed there)."""
    hidden0: torch.Tensor
    """(1, B, H) GRU state before each sequence's first step (stored while acting)."""
    actions: torch.Tensor
    """(L, B) actions taken."""
    log_probs: torch.Tensor
    """(L, B) log π_old(a|s)."""
    values: torch.Tensor
    """(L, B) V_old(s)."""
    advantages: torch.Tensor
    """(L, B) GAE advantages."""
    returns: torch.Tensor
    """(L, B) value targets."""
    targets: dict[str, torch.Tensor]
    """Ground truth for auxiliary losses, (L, B, ...) each (e.g. ``goal_vector``, ``oracle_action``)."""


class Rollout:
    """One rollout of ``num_steps`` × ``num_envs`` transitions, preallocated on ``device``.

    ``hiddens[t]`` is the GRU state the policy had *before* acting on ``obs[t]``; PPO replays
    sequences of ``sequence_length`` steps from those stored states (full backpropagation through
    time over the whole rollout when ``sequence_length == num_steps``).
    """

    def __init__(
        self,
        *,
        num_steps: int,
        num_envs: int,
        obs_shapes: dict[str, tuple[tuple[int, ...], torch.dtype]],
        target_shapes: dict[str, tuple[tuple[int, ...], torch.dtype]],
        hidden_size: int,
        device: torch.device | str,
    ) -> None:
        self.num_steps, self.num_envs = num_steps, num_envs
        shape = (num_steps, num_envs)
        self.obs = {k: torch.zeros(shape + s, dtype=d, device=device) for k, (s, d) in obs_shapes.items()}
        self.targets = {
            k: torch.zeros(shape + s, dtype=d, device=device) for k, (s, d) in target_shapes.items()
        }
        self.hiddens = torch.zeros((*shape, hidden_size), device=device)
        self.episode_starts = torch.zeros(shape, device=device)
        self.actions = torch.zeros(shape, dtype=torch.long, device=device)
        self.log_probs = torch.zeros(shape, device=device)
        self.values = torch.zeros(shape, device=device)
        self.rewards = torch.zeros(shape, device=device)
        self.dones = torch.zeros(shape, device=device)

    def write_obs(self, t: int, obs: dict[str, np.ndarray]) -> dict[str, torch.Tensor]:
        """Copies the env's observation buffers into step ``t`` (one copy: avsim's buffers are
        overwritten by the next step) and returns the stored tensors."""
        for key, buf in self.obs.items():
            buf[t].copy_(torch.from_numpy(np.asarray(obs[key])), non_blocking=True)
        return {key: buf[t] for key, buf in self.obs.items()}

    def minibatches(
        self,
        *,
        advantages: torch.Tensor,
        returns: torch.Tensor,
        sequence_length: int,
        num_minibatches: int,
        generator: torch.Generator | None = None,
    ) -> Iterator[Minibatch]:
        """Cut the rollout into sequences of ``sequence_length`` steps per env, shuffle them, and
        yield ``num_minibatches`` minibatches of whole sequences."""
        steps, n, length = self.num_steps, self.num_envs, sequence_length
        chunks = steps // length
        total = chunks * n
        # Sequence j = c·N + i holds env i's steps c·L … c·L + L − 1; a minibatch gathers its
        # sequences straight from the (chunks, L, N, ...) view, one copy per tensor.
        fields = {
            "episode_starts": self.episode_starts,
            "actions": self.actions,
            "log_probs": self.log_probs,
            "values": self.values,
            "advantages": advantages,
            "returns": returns,
        }
        first_hidden = self.hiddens[::length].reshape(total, -1)  # the state before each sequence
        order = torch.randperm(total, generator=generator).to(self.actions.device)
        per = total // num_minibatches
        for start in range(0, per * num_minibatches, per):
            idx = order[start : start + per]
            chunk, env = idx // n, idx % n

            def gather(x: torch.Tensor, chunk: torch.Tensor = chunk, env: torch.Tensor = env) -> torch.Tensor:
                view = x.view(chunks, length, n, *x.shape[2:]).transpose(0, 1)  # (L, chunks, N, ...)
                return view[:, chunk, env]  # (L, B, ...), contiguous

            picked = {k: gather(v) for k, v in fields.items()}
            yield Minibatch(
                obs={k: gather(v) for k, v in self.obs.items()},
                hidden0=first_hidden[idx].unsqueeze(0),
                targets={k: gather(v) for k, v in self.targets.items()},
                **picked,
            )
