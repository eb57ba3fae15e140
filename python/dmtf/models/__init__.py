"""Policies by name: the DMTF model, its ablations and the fusion baselines it is compared to.

``build_policy(variant, spec, cfg)`` returns an :class:`ActorCritic`; ``VARIANTS`` lists the names.
"""

from __future__ import annotations

from collections.abc import Callable

from torch import nn

from dmtf.config import AidsConfig, ModelConfig
from dmtf.models.dmtf import DMTFFusion
from dmtf.models.encoders import AudioCNN, ObsSpec, VisualCNN
from dmtf.models.fusion import ConcatFusion, MeanFusion, ProductFusion, SelfAttentionFusion
from dmtf.models.heads import add_aux_heads
from dmtf.models.policy import NUM_ACTIONS, ActorCritic

VARIANTS: dict[str, Callable[[ObsSpec, ModelConfig], nn.Module]] = {
    "av-nav": ConcatFusion,
    "mean": MeanFusion,
    "product": ProductFusion,
    "self-attention": SelfAttentionFusion,
    "dmtf": DMTFFusion,
    "dmtf-wo-mti": lambda spec, cfg: DMTFFusion(spec, cfg, num_queries=1),
    "dmtf-wo-pe": lambda spec, cfg: DMTFFusion(spec, cfg, patch_audio=False),
    "dmtf-wo-ensa": lambda spec, cfg: DMTFFusion(spec, cfg, use_encoders=False),
}
"""Fusion constructor per policy variant name."""


def build_policy(
    variant: str, spec: ObsSpec, cfg: ModelConfig, aids: AidsConfig | None = None
) -> ActorCritic:
    """The actor-critic for ``variant``, with the auxiliary heads that ``aids`` enables; unknown
    names raise ValueError listing the valid ones, and so does a set-matching loss without queries."""
    if variant not in VARIANTS:
        raise ValueError(f"unknown policy variant {variant!r}; valid variants: {', '.join(VARIANTS)}")
    set_matching = aids is not None and aids.set_matching_coef > 0
    if set_matching and not variant.startswith("dmtf"):
        raise ValueError(
            f"aids.set_matching_coef needs a DMTF variant (it supervises the target queries), not {variant!r}"
        )
    policy = ActorCritic(VARIANTS[variant](spec, cfg), cfg.hidden_size)
    if aids is not None:
        add_aux_heads(policy, goal=aids.goal_head_coef > 0, set_matching=set_matching, d_model=cfg.d_model)
    return policy


def count_parameters(module: nn.Module) -> int:
    """Trainable parameters."""
    return sum(p.numel() for p in module.parameters() if p.requires_grad)


__all__ = [
    "NUM_ACTIONS",
    "VARIANTS",
    "ActorCritic",
    "AudioCNN",
    "ObsSpec",
    "VisualCNN",
    "build_policy",
    "count_parameters",
]
