"""Optional auxiliary losses supervised by the simulator's ground truth (off unless their weight > 0).

- **Goal head** (SAVi's goal descriptor, Chen et al. 2021): from the policy state (the GRU output),
  predict where the goal is relative to the agent — ``(log(1 + distance), cos θ, sin θ)`` with θ the
  goal's angle (positive to the left) — against ``infos["goal_vector"]`` (env ``goal_info=True``).
- **Set matching** (the DMTF paper's set-matching loss made concrete): each of the T decoded target
  queries classifies one element of the step's target set {the oracle's next action, the goal's
  direction sector} or "no target". Targets are assigned to queries by an exact minimum-cost matching
  (Hungarian, DETR-style) on −log p, matched queries learn their target's class and unmatched ones
  the "no target" class with weight :data:`NO_TARGET_WEIGHT`. Needs ``infos["oracle_action"]`` and
  ``infos["goal_vector"]`` and a DMTF policy (it has queries).

The heads are built by :mod:`dmtf.models.heads`.
"""

from __future__ import annotations

import itertools
import math

import torch
from torch import nn

from dmtf.models.heads import DIRECTION_SECTORS

NO_TARGET_WEIGHT = 0.1
"""Weight of the "no target" class for unmatched queries (DETR's ``eos_coef``)."""


def goal_targets(goal_vector: torch.Tensor) -> torch.Tensor:
    """(..., 2) (distance m, angle rad) → (..., 3) (log(1 + distance), cos θ, sin θ)."""
    distance, angle = goal_vector[..., 0], goal_vector[..., 1]
    return torch.stack([torch.log1p(distance), torch.cos(angle), torch.sin(angle)], dim=-1)


def goal_loss(head: nn.Module, states: torch.Tensor, goal_vector: torch.Tensor) -> torch.Tensor:
    """Mean squared error of the goal head on GRU outputs ``states`` (..., H) against the targets."""
    return ((head(states) - goal_targets(goal_vector)) ** 2).sum(-1).mean()


def direction_sector(angle: torch.Tensor) -> torch.Tensor:
    """Sector index 0..7 of an angle in radians (sector 0 centred straight ahead, counter-clockwise)."""
    width = 2 * math.pi / DIRECTION_SECTORS
    return torch.remainder(torch.round(angle / width), DIRECTION_SECTORS).long()


def set_targets(oracle_action: torch.Tensor, goal_vector: torch.Tensor, num_actions: int) -> torch.Tensor:
    """The target set per sample as class indices, (..., 2): [oracle action, ``num_actions`` +
    direction sector]; class ``num_actions + DIRECTION_SECTORS`` is "no target"."""
    sector = num_actions + direction_sector(goal_vector[..., 1])
    return torch.stack([oracle_action.long(), sector], dim=-1)


def min_cost_assignment(cost: torch.Tensor) -> torch.Tensor:
    """Exact minimum-cost matching of K targets to T queries, batched.

    Args:
        cost: (B, T, K) cost of giving target k to query q.

    Returns:
        (B, T) long: the target matched to each query, or −1 for an unmatched query. min(T, K)
        pairs are matched, each query and target at most once, with the smallest total cost
        (what ``scipy.optimize.linear_sum_assignment`` returns). Sets here are tiny (T ≤ 8, K = 2),
        so every injective assignment is enumerated at once instead of running Hungarian's loop.
    """
    batch, queries, targets = cost.shape
    pairs = min(queries, targets)
    if queries >= targets:  # choose a distinct query for each target
        options = torch.tensor(list(itertools.permutations(range(queries), targets)), device=cost.device)
        totals = cost[:, options, torch.arange(targets, device=cost.device)].sum(-1)  # (B, P)
        best = options[totals.argmin(dim=1)]  # (B, K): query of each target
        matched = torch.full((batch, queries), -1, dtype=torch.long, device=cost.device)
        matched.scatter_(1, best, torch.arange(targets, device=cost.device).expand(batch, -1))
        return matched
    # fewer queries than targets: choose a distinct target for each query
    options = torch.tensor(list(itertools.permutations(range(targets), pairs)), device=cost.device)
    totals = cost[:, torch.arange(queries, device=cost.device), options].sum(-1)  # (B, P)
    return options[totals.argmin(dim=1)]


def set_matching_loss(head: nn.Module, queries: torch.Tensor, targets: torch.Tensor) -> torch.Tensor:
    """DETR-style set loss of the query classifications.

    Args:
        head: linear classifier d_model → actions + direction sectors + "no target" (the last).
        queries: (..., T, d_model) decoded target queries.
        targets: (..., K) target classes (see :func:`set_targets`).

    Returns:
        Scalar: the weighted cross-entropy of every query's class after matching, averaged.
    """
    q = queries.reshape(-1, *queries.shape[-2:])
    tgt = targets.reshape(-1, targets.shape[-1])
    log_probs = torch.log_softmax(head(q).float(), dim=-1)  # (B, T, C)
    no_target = log_probs.shape[-1] - 1
    with torch.no_grad():
        cost = -log_probs.gather(2, tgt.unsqueeze(1).expand(-1, q.shape[1], -1))  # (B, T, K)
        matched = min_cost_assignment(cost)
        labels = torch.where(matched >= 0, tgt.gather(1, matched.clamp(min=0)), no_target)
        weights = torch.where(matched >= 0, 1.0, NO_TARGET_WEIGHT)
    nll = -log_probs.gather(2, labels.unsqueeze(-1)).squeeze(-1)
    return (weights * nll).sum() / weights.sum()
