"""Baseline fusion modules: AV-Nav ``concat``, element-wise ``mean`` and ``product``, ``self_attention``.

Each module maps the observation dict to one feature vector per sample (the GRU input) and returns
``(features (B, output_size), extras)``; ``extras`` is an empty dict for these baselines.
"""

from __future__ import annotations

import torch
from torch import nn

from dmtf.config import ModelConfig
from dmtf.models.attention import Encoder, EncoderLayer
from dmtf.models.encoders import AudioCNN, ObsSpec, VisualCNN


class _ModalityFeatures(nn.Module):
    """AV-Nav CNN features per modality: visual (depth+RGB), audio, and the raw point goal."""

    def __init__(self, spec: ObsSpec, cfg: ModelConfig) -> None:
        super().__init__()
        self.spec = spec
        self.visual = VisualCNN(spec, cfg.feature_size) if spec.visual else None
        self.audio = AudioCNN(spec, cfg.feature_size) if spec.has_audio else None
        if self.visual is None and self.audio is None and not spec.has_goal:
            raise ValueError("the policy needs at least one of depth, rgb, spectrogram, pointgoal")

    def forward(self, obs: dict[str, torch.Tensor]) -> list[torch.Tensor]:
        feats = []
        if self.visual is not None:
            feats.append(self.visual(obs))
        if self.audio is not None:
            feats.append(self.audio(obs))
        return feats


class ConcatFusion(nn.Module):
    """AV-Nav: concatenate [point goal, visual 512, audio 512] as the GRU input."""

    def __init__(self, spec: ObsSpec, cfg: ModelConfig) -> None:
        super().__init__()
        self.encoders = _ModalityFeatures(spec, cfg)
        n = (self.encoders.visual is not None) + (self.encoders.audio is not None)
        self.output_size = n * cfg.feature_size + (2 if spec.has_goal else 0)

    def forward(self, obs: dict[str, torch.Tensor]) -> tuple[torch.Tensor, dict[str, torch.Tensor]]:
        feats = self.encoders(obs)
        if self.encoders.spec.has_goal:
            feats.insert(0, obs["pointgoal"].float())
        return torch.cat(feats, dim=-1), {}


class _ElementwiseFusion(nn.Module):
    """Project each modality's feature (and the point goal) to ``feature_size`` and combine them."""

    def __init__(self, spec: ObsSpec, cfg: ModelConfig) -> None:
        super().__init__()
        self.encoders = _ModalityFeatures(spec, cfg)
        self.goal = nn.Sequential(nn.Linear(2, cfg.feature_size), nn.ReLU()) if spec.has_goal else None
        self.output_size = cfg.feature_size

    def modality_features(self, obs: dict[str, torch.Tensor]) -> list[torch.Tensor]:
        feats = self.encoders(obs)
        if self.goal is not None:
            feats.append(self.goal(obs["pointgoal"].float()))
        return feats


class MeanFusion(_ElementwiseFusion):
    """Element-wise mean of the 512-d modality features."""

    def forward(self, obs: dict[str, torch.Tensor]) -> tuple[torch.Tensor, dict[str, torch.Tensor]]:
        return torch.stack(self.modality_features(obs), dim=0).mean(dim=0), {}


class ProductFusion(_ElementwiseFusion):
    """Element-wise product of the 512-d modality features."""

    def forward(self, obs: dict[str, torch.Tensor]) -> tuple[torch.Tensor, dict[str, torch.Tensor]]:
        feats = self.modality_features(obs)
        out = feats[0]
        for f in feats[1:]:
            out = out * f
        return out, {}


class SelfAttentionFusion(_ElementwiseFusion):
    """Tokens = modality features (+ modality embedding), a transformer encoder, mean-pooled."""

    def __init__(self, spec: ObsSpec, cfg: ModelConfig) -> None:
        super().__init__(spec, cfg)
        enc = self.encoders
        n_tokens = (enc.visual is not None) + (enc.audio is not None) + (self.goal is not None)
        self.proj = nn.Linear(cfg.feature_size, cfg.d_model)
        self.modality = nn.Parameter(torch.zeros(n_tokens, cfg.d_model))
        nn.init.normal_(self.modality, std=0.02)
        layer = EncoderLayer(cfg.d_model, cfg.num_heads, cfg.ff_dim, cfg.dropout)
        self.encoder = Encoder(layer, max(1, cfg.num_encoder_layers))
        self.output_size = cfg.d_model

    def forward(self, obs: dict[str, torch.Tensor]) -> tuple[torch.Tensor, dict[str, torch.Tensor]]:
        tokens = self.proj(torch.stack(self.modality_features(obs), dim=1)) + self.modality
        return self.encoder(tokens).mean(dim=1), {}
