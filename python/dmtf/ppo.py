"""Recurrent PPO (clipped surrogate, optional clipped value loss, entropy bonus), CleanRL-style.

``ppo_loss`` is the algorithm; ``ppo_update`` is the plumbing around it (epochs, minibatches by
environment, mixed precision, gradient sync for DD-PPO, gradient clipping).
"""

from __future__ import annotations

import contextlib
from collections.abc import Callable

import torch
from torch import nn

from dmtf.config import PPOConfig
from dmtf.models.policy import ActorCritic
from dmtf.rollout import RolloutStorage


def ppo_loss(new_log_probs: torch.Tensor, old_log_probs: torch.Tensor, advantages: torch.Tensor,
             new_values: torch.Tensor, old_values: torch.Tensor, returns: torch.Tensor, entropy: torch.Tensor,
             clip_coef: float, clip_value_loss: bool, value_coef: float, entropy_coef: float
             ) -> tuple[torch.Tensor, dict[str, torch.Tensor]]:
    """The PPO objective to minimise and its parts.

    loss = mean(max(−A·ρ, −A·clip(ρ, 1−ε, 1+ε))) + c_v · ½·mean(max((V−R)², (V_clip−R)²)) − c_e · mean(H),
    with ρ = exp(log π − log π_old) and V_clip = V_old + clip(V − V_old, −ε, ε) (or ½·mean((V−R)²)
    without value clipping).

    Returns:
        (loss, {"policy_loss", "value_loss", "entropy", "approx_kl", "clipfrac"}), stats detached.
    """
    log_ratio = new_log_probs - old_log_probs
    ratio = log_ratio.exp()
    policy_loss = torch.max(-advantages * ratio, -advantages * ratio.clamp(1 - clip_coef, 1 + clip_coef)).mean()
    if clip_value_loss:
        clipped = old_values + (new_values - old_values).clamp(-clip_coef, clip_coef)
        value_loss = 0.5 * torch.max((new_values - returns) ** 2, (clipped - returns) ** 2).mean()
    else:
        value_loss = 0.5 * ((new_values - returns) ** 2).mean()
    entropy_mean = entropy.mean()
    loss = policy_loss + value_coef * value_loss - entropy_coef * entropy_mean
    with torch.no_grad():
        stats = {
            "policy_loss": policy_loss.detach(),
            "value_loss": value_loss.detach(),
            "entropy": entropy_mean.detach(),
            "approx_kl": ((ratio - 1) - log_ratio).mean(),  # the k3 estimator (Schulman)
            "clipfrac": ((ratio - 1.0).abs() > clip_coef).float().mean(),
        }
    return loss, stats


def explained_variance(values: torch.Tensor, returns: torch.Tensor) -> float:
    """1 − Var[R − V] / Var[R] (NaN when returns are constant)."""
    var = returns.var()
    return float("nan") if var == 0 else float(1 - (returns - values).var() / var)


def amp_context(device: torch.device, mode: str) -> contextlib.AbstractContextManager:
    """``torch.autocast`` on CUDA for ``bf16``/``fp16``; a no-op on CPU or with ``off``."""
    if device.type != "cuda" or mode == "off":
        return contextlib.nullcontext()
    return torch.autocast("cuda", dtype=torch.bfloat16 if mode == "bf16" else torch.float16)


def ppo_update(policy: ActorCritic, optimizer: torch.optim.Optimizer, storage: RolloutStorage,
               advantages: torch.Tensor, returns: torch.Tensor, cfg: PPOConfig, clip_coef: float,
               scaler: torch.amp.GradScaler | None = None, amp_mode: str = "off",
               sync_gradients: Callable[[nn.Module], None] | None = None,
               generator: torch.Generator | None = None) -> dict[str, float]:
    """``cfg.epochs`` passes over the rollout in minibatches by environment; returns mean stats."""
    device = storage.actions.device
    totals: dict[str, float] = {}
    count = 0
    for _ in range(cfg.epochs):
        for batch in storage.minibatches(advantages, returns, cfg.num_minibatches, generator):
            adv = batch["advantages"]
            if cfg.normalize_advantages:
                adv = (adv - adv.mean()) / (adv.std() + 1e-8)
            obs = {k[4:]: v for k, v in batch.items() if k.startswith("obs.")}
            with amp_context(device, amp_mode):
                new_log_probs, new_values, entropy = policy.evaluate_actions(
                    obs, batch["hidden0"], batch["masks"], batch["actions"])
            loss, stats = ppo_loss(new_log_probs.float(), batch["log_probs"], adv, new_values.float(),
                                   batch["values"], batch["returns"], entropy.float(), clip_coef,
                                   cfg.clip_value_loss, cfg.value_coef, cfg.entropy_coef)
            optimizer.zero_grad(set_to_none=True)
            if scaler is not None:
                scaler.scale(loss).backward()
                scaler.unscale_(optimizer)
            else:
                loss.backward()
            if sync_gradients is not None:
                sync_gradients(policy)
            grad_norm = nn.utils.clip_grad_norm_(policy.parameters(), cfg.max_grad_norm)
            if scaler is not None:
                scaler.step(optimizer)
                scaler.update()
            else:
                optimizer.step()
            stats["loss"], stats["grad_norm"] = loss.detach(), grad_norm.detach()
            for k, v in stats.items():
                totals[k] = totals.get(k, 0.0) + float(v)
            count += 1
    return {k: v / count for k, v in totals.items()}
