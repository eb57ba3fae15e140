"""Policies by name: the DMTF model, its ablations and the fusion baselines it is compared to.

``build_policy(variant, spec, cfg)`` returns an :class:`ActorCritic`; ``VARIANTS`` lists the names.
"""

from __future__ import annotations

from collections.abc import Callable

from torch import nn

from dmtf.config import ModelConfig
from dmtf.models.dmtf import DMTFFusion
from dmtf.models.encoders import AudioCNN, ObsSpec, VisualCNN
from dmtf.models.fusion import ConcatFusion, MeanFusion, ProductFusion, SelfAttentionFusion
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


def build_policy(variant: str, spec: ObsSpec, cfg: ModelConfig) -> ActorCritic:
    """The actor-critic for ``variant``; unknown names raise ValueError listing the valid ones."""
    if variant not in VARIANTS:
        raise ValueError(f"unknown policy variant {variant!r}; valid variants: {', '.join(VARIANTS)}")
    return ActorCritic(VARIANTS[variant](spec, cfg), cfg.hidden_size)


def count_parameters(module: nn.Module) -> int:
    """Trainable parameters."""
    return sum(p.numel() for p in module.parameters() if p.requires_grad)


__all__ = ["NUM_ACTIONS", "VARIANTS", "ActorCritic", "AudioCNN", "ObsSpec", "VisualCNN", "build_policy",
           "count_parameters"]
