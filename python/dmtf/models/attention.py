"""Batch-first multi-head attention and a post-norm transformer encoder, lean in memory traffic.

Same parameters, names, initialisation (and so random-number draws) and equations as
``nn.MultiheadAttention(batch_first=True)``, ``nn.TransformerEncoderLayer(norm_first=False,
activation="relu")`` and ``nn.TransformerEncoder``, so checkpoints load either way. Why not those
modules: in training mode ``nn.MultiheadAttention`` transposes batch-first inputs to sequence-first
and back and splits its packed projection through ``contiguous`` copies, whose backward fills and
adds zero tensors of the whole (3, L, B, d) projection. Here the packed projection is viewed as
(B, L, 3, heads, d_head) and handed to ``scaled_dot_product_attention`` as strided views: one copy
per attention, for its output. Measured on the ``cpu-default`` policy: the PPO minibatch
(forward + backward) and acting both ≈ 10 % faster (docs/BENCHMARKS.md, "Learner").
"""

from __future__ import annotations

import copy
import math

import torch
from torch import nn
from torch.nn import functional as F


class Attention(nn.Module):
    """Multi-head attention over batch-first (B, L, d) tokens.

    ``forward(x)`` is self-attention; ``forward(x, memory)`` lets the queries ``x`` attend to
    ``memory`` (B, S, d). With ``need_weights`` it also returns the attention weights
    (B, heads, L, S) (softmax(QKᵀ/√d_head), before dropout) and computes the product explicitly.
    """

    def __init__(self, d_model: int, num_heads: int, dropout: float = 0.0) -> None:
        super().__init__()
        if d_model % num_heads:
            raise ValueError(f"d_model {d_model} is not divisible by num_heads {num_heads}")
        self.d_model, self.num_heads, self.dropout = d_model, num_heads, dropout
        self.in_proj_weight = nn.Parameter(torch.empty(3 * d_model, d_model))
        self.in_proj_bias = nn.Parameter(torch.empty(3 * d_model))
        self.out_proj = nn.Linear(d_model, d_model)
        # nn.MultiheadAttention._reset_parameters, after out_proj's own initialisation.
        nn.init.xavier_uniform_(self.in_proj_weight)
        nn.init.zeros_(self.in_proj_bias)
        nn.init.zeros_(self.out_proj.bias)

    def _heads(self, x: torch.Tensor, parts: int) -> tuple[torch.Tensor, ...]:
        """(B, L, parts·d) → ``parts`` views of shape (B, heads, L, d_head)."""
        b, n, _ = x.shape
        return x.view(b, n, parts, self.num_heads, -1).permute(2, 0, 3, 1, 4).unbind(0)

    def self_attention_weights(self, x: torch.Tensor) -> torch.Tensor:
        """softmax(QKᵀ/√d_head) of self-attention over ``x`` (B, L, d) → (B, heads, L, L), without
        computing the output (no dropout, no random draw)."""
        d = self.d_model
        q, k = self._heads(F.linear(x, self.in_proj_weight[: 2 * d], self.in_proj_bias[: 2 * d]), 2)
        return _softmax_scores(q, k)

    def forward(
        self, x: torch.Tensor, memory: torch.Tensor | None = None, *, need_weights: bool = False
    ) -> tuple[torch.Tensor, torch.Tensor | None]:
        d = self.d_model
        w, bias = self.in_proj_weight, self.in_proj_bias
        if memory is None:
            q, k, v = self._heads(F.linear(x, w, bias), 3)
        else:
            (q,) = self._heads(F.linear(x, w[:d], bias[:d]), 1)
            k, v = self._heads(F.linear(memory, w[d:], bias[d:]), 2)
        dropout = self.dropout if self.training else 0.0
        weights = None
        if need_weights:
            weights = _softmax_scores(q, k)
            out = F.dropout(weights, dropout, self.training) @ v
        else:
            out = F.scaled_dot_product_attention(q, k, v, dropout_p=dropout)
        b, _, n, _ = out.shape
        return self.out_proj(out.transpose(1, 2).reshape(b, n, d)), weights


def _softmax_scores(q: torch.Tensor, k: torch.Tensor) -> torch.Tensor:
    """Attention weights softmax(QKᵀ/√d_head) of per-head queries and keys (B, heads, L|S, d_head)."""
    return torch.softmax(q @ k.transpose(-1, -2) / math.sqrt(q.shape[-1]), dim=-1)


class EncoderLayer(nn.Module):
    """Post-norm transformer encoder layer: x ← LN(x + SA(x)); x ← LN(x + FF(x)), ReLU."""

    def __init__(self, d_model: int, num_heads: int, ff_dim: int, dropout: float = 0.0) -> None:
        super().__init__()
        self.self_attn = Attention(d_model, num_heads, dropout)
        self.linear1 = nn.Linear(d_model, ff_dim)
        self.linear2 = nn.Linear(ff_dim, d_model)
        self.norm1, self.norm2 = nn.LayerNorm(d_model), nn.LayerNorm(d_model)
        self.dropout = nn.Dropout(dropout)

    def forward(self, x: torch.Tensor) -> torch.Tensor:
        x = self.norm1(x + self.dropout(self.self_attn(x)[0]))
        return self.norm2(x + self.dropout(self.linear2(self.dropout(F.relu(self.linear1(x))))))


class Encoder(nn.Module):
    """``num_layers`` encoder layers in sequence, all initialised alike (as ``nn.TransformerEncoder``
    clones one layer)."""

    def __init__(self, layer: EncoderLayer, num_layers: int) -> None:
        super().__init__()
        self.layers = nn.ModuleList(copy.deepcopy(layer) for _ in range(num_layers))

    def forward(self, x: torch.Tensor) -> torch.Tensor:
        for layer in self.layers:
            x = layer(x)
        return x
