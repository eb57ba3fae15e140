"""Rollout storage (preallocated tensors indexed [step, env]) and GAE.

Autoreset: training runs the env in Gymnasium's **SAME_STEP** mode. When env i ends at step t, the
observation returned by that same ``step`` call is already the next episode's first observation (so no
transition is wasted and none needs masking), and ``infos["final_obs"]`` holds the episode's last
observation, whose value V(final_obs) is bootstrapped when the episode was *truncated* (time limit)
but not when it *terminated* (STOP).
"""

from __future__ import annotations

from collections.abc import Iterator

import numpy as np
import torch


def obs_to_torch(obs: dict[str, np.ndarray], device: torch.device | str) -> dict[str, torch.Tensor]:
    """Batched numpy observations → tensors on ``device`` (dtypes kept; uint8 RGB stays uint8)."""
    return {k: torch.as_tensor(np.asarray(v)).to(device, non_blocking=True) for k, v in obs.items()}


def compute_gae(rewards: torch.Tensor, values: torch.Tensor, terminated: torch.Tensor, truncated: torch.Tensor,
                final_values: torch.Tensor, next_value: torch.Tensor, gamma: float, gae_lambda: float
                ) -> tuple[torch.Tensor, torch.Tensor]:
    """Generalised advantage estimation with separate terminated / truncated handling.

    All inputs are (T, N) except ``next_value`` (N,), the value of the observation after the last step.
    At a step that ends an episode the next stored value belongs to a new episode and is cut; a
    truncated (not terminated) step bootstraps ``final_values[t]`` = V(final observation) instead::

        δ_t = r_t + γ·[(1 − done_t)·V_{t+1} + trunc_t·(1 − term_t)·V_final,t] − V_t
        A_t = δ_t + γλ·(1 − done_t)·A_{t+1}

    Returns:
        (advantages (T, N), returns = advantages + values (T, N)).
    """
    steps = rewards.shape[0]
    term, trunc = terminated.float(), truncated.float()
    done = torch.clamp(term + trunc, max=1.0)
    bootstrap_final = trunc * (1.0 - term) * final_values
    advantages = torch.zeros_like(rewards)
    last = torch.zeros_like(next_value)
    for t in reversed(range(steps)):
        following = next_value if t == steps - 1 else values[t + 1]
        delta = rewards[t] + gamma * ((1.0 - done[t]) * following + bootstrap_final[t]) - values[t]
        last = delta + gamma * gae_lambda * (1.0 - done[t]) * last
        advantages[t] = last
    return advantages, advantages + values


class RolloutStorage:
    """One rollout of ``num_steps`` × ``num_envs`` transitions, preallocated on ``device``.

    ``masks[t]`` is 0.0 where ``obs[t]`` starts an episode (the GRU state is reset there);
    ``hidden0`` is the GRU state before step 0, so PPO can replay each env's sequence exactly.
    """

    def __init__(self, num_steps: int, num_envs: int, observation_space, sensors: tuple[str, ...],
                 hidden_size: int, device: torch.device | str) -> None:
        self.num_steps, self.num_envs = num_steps, num_envs
        t, n = num_steps, num_envs
        self.obs = {}
        for key in sensors:
            space = observation_space[key]
            dtype = torch.uint8 if space.dtype == np.uint8 else torch.float32
            self.obs[key] = torch.zeros((t, n, *space.shape), dtype=dtype, device=device)
        self.actions = torch.zeros((t, n), dtype=torch.long, device=device)
        self.log_probs = torch.zeros((t, n), device=device)
        self.values = torch.zeros((t, n), device=device)
        self.rewards = torch.zeros((t, n), device=device)
        self.terminated = torch.zeros((t, n), device=device)
        self.truncated = torch.zeros((t, n), device=device)
        self.final_values = torch.zeros((t, n), device=device)
        self.masks = torch.zeros((t, n), device=device)
        self.hidden0 = torch.zeros((1, n, hidden_size), device=device)

    def insert(self, t: int, obs: dict[str, torch.Tensor], masks: torch.Tensor, actions: torch.Tensor,
               log_probs: torch.Tensor, values: torch.Tensor, rewards: torch.Tensor, terminated: torch.Tensor,
               truncated: torch.Tensor, final_values: torch.Tensor) -> None:
        """Write step ``t`` for all envs."""
        for key, buf in self.obs.items():
            buf[t].copy_(obs[key])
        self.masks[t] = masks
        self.actions[t] = actions
        self.log_probs[t] = log_probs
        self.values[t] = values
        self.rewards[t] = rewards
        self.terminated[t] = terminated
        self.truncated[t] = truncated
        self.final_values[t] = final_values

    def minibatches(self, advantages: torch.Tensor, returns: torch.Tensor, num_minibatches: int,
                    generator: torch.Generator | None = None) -> Iterator[dict[str, torch.Tensor]]:
        """Shuffle envs and yield ``num_minibatches`` slices by environment (whole sequences)."""
        order = torch.randperm(self.num_envs, generator=generator).to(self.actions.device)
        per = self.num_envs // num_minibatches
        for start in range(0, per * num_minibatches, per):
            idx = order[start : start + per]
            batch = {f"obs.{k}": v[:, idx] for k, v in self.obs.items()}
            batch.update(masks=self.masks[:, idx], actions=self.actions[:, idx], log_probs=self.log_probs[:, idx],
                         values=self.values[:, idx], advantages=advantages[:, idx], returns=returns[:, idx],
                         hidden0=self.hidden0[:, idx])
            yield batch
