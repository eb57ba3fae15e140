"""Auxiliary heads attached to a policy for the optional losses of :mod:`dmtf.auxiliary`.

They live in ``ActorCritic.aux_heads`` so that checkpoints save and restore them with the policy;
acting never uses them.
"""

from __future__ import annotations

from torch import nn

from dmtf.models.policy import ActorCritic

GOAL_HEAD, SET_HEAD = "goal", "set"
"""Keys of the heads in ``ActorCritic.aux_heads``."""
GOAL_OUTPUTS = 3
"""The goal head predicts (log(1 + distance m), cos θ, sin θ)."""
DIRECTION_SECTORS = 8
"""The set loss's direction target: the goal's angle θ in 8 sectors of 45°."""


def add_aux_heads(policy: ActorCritic, *, goal: bool, set_matching: bool, d_model: int) -> None:
    """Attach the heads of the enabled losses: a linear goal head on the GRU output, and a linear
    classifier of each decoded target query (DMTF) into the policy's action classes, the
    :data:`DIRECTION_SECTORS` direction sectors and "no target" (:mod:`dmtf.auxiliary`)."""
    if goal:
        policy.aux_heads[GOAL_HEAD] = nn.Linear(policy.hidden_size, GOAL_OUTPUTS)
    if set_matching:
        policy.aux_heads[SET_HEAD] = nn.Linear(d_model, policy.num_actions + DIRECTION_SECTORS + 1)
