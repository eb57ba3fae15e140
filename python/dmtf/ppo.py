"""Recurrent PPO (clipped surrogate, optional clipped value loss, entropy bonus), CleanRL-style, plus
the optional auxiliary losses of :mod:`dmtf.auxiliary`.

``ppo_loss`` is the algorithm; ``ppo_update`` is the plumbing around it (epochs, minibatches of whole
GRU sequences, mixed precision, gradient sync for DD-PPO, gradient clipping).
"""

from __future__ import annotations

import contextlib
from collections.abc import Callable

import torch
from torch import nn

from dmtf import auxiliary
from dmtf.config import AidsConfig, PPOConfig
from dmtf.models.heads import GOAL_HEAD, SET_HEAD
from dmtf.models.policy import ActorCritic
from dmtf.rollout import Minibatch, Rollout


def ppo_loss(
    *,
    new_log_probs: torch.Tensor,
    old_log_probs: torch.Tensor,
    advantages: torch.Tensor,
    new_values: torch.Tensor,
    old_values: torch.Tensor,
    returns: torch.Tensor,
    entropy: torch.Tensor,
    clip_coef: float,
    clip_value_loss: bool,
    value_coef: float,
    entropy_coef: float,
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
    policy_loss = torch.max(
        -advantages * ratio, -advantages * ratio.clamp(1 - clip_coef, 1 + clip_coef)
    ).mean()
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


def auxiliary_losses(
    policy: ActorCritic,
    *,
    states: torch.Tensor,
    extras: dict[str, torch.Tensor],
    targets: dict[str, torch.Tensor],
    aids: AidsConfig,
) -> dict[str, tuple[float, torch.Tensor]]:
    """The enabled auxiliary losses as name → (weight, loss) (weights may be 0: the loss is still
    computed, so that a test can compare; the trainer only enables heads with a weight > 0)."""
    out: dict[str, tuple[float, torch.Tensor]] = {}
    heads = policy.aux_heads
    if GOAL_HEAD in heads:
        loss = auxiliary.goal_loss(heads[GOAL_HEAD], states, targets["goal_vector"])
        out["goal_loss"] = (aids.goal_head_coef, loss)
    if SET_HEAD in heads:
        set_targets = auxiliary.set_targets(
            targets["oracle_action"], targets["goal_vector"], policy.num_actions
        )
        loss = auxiliary.set_matching_loss(heads[SET_HEAD], extras["queries"], set_targets)
        out["set_loss"] = (aids.set_matching_coef, loss)
    return out


def amp_context(device: torch.device, mode: str) -> contextlib.AbstractContextManager:
    """``torch.autocast`` on CUDA for ``bf16``/``fp16``; a no-op on CPU or with ``off``."""
    if device.type != "cuda" or mode == "off":
        return contextlib.nullcontext()
    return torch.autocast("cuda", dtype=torch.bfloat16 if mode == "bf16" else torch.float16)


def minibatch_loss(
    policy: ActorCritic,
    batch: Minibatch,
    *,
    cfg: PPOConfig,
    aids: AidsConfig,
    clip_coef: float,
    amp_mode: str,
) -> tuple[torch.Tensor, dict[str, torch.Tensor]]:
    """PPO loss plus the weighted auxiliary losses of one minibatch, and their stats."""
    advantages = batch.advantages
    if cfg.normalize_advantages and advantages.numel() > 1:
        advantages = (advantages - advantages.mean()) / (advantages.std() + 1e-8)
    with amp_context(batch.actions.device, amp_mode):
        log_probs, values, entropy, states, extras = policy.evaluate_actions(
            batch.obs, batch.hidden0, batch.episode_starts, batch.actions
        )
    loss, stats = ppo_loss(
        new_log_probs=log_probs.float(),
        old_log_probs=batch.log_probs,
        advantages=advantages,
        new_values=values.float(),
        old_values=batch.values,
        returns=batch.returns,
        entropy=entropy.float(),
        clip_coef=clip_coef,
        clip_value_loss=cfg.clip_value_loss,
        value_coef=cfg.value_coef,
        entropy_coef=cfg.entropy_coef,
    )
    for name, (weight, aux_loss) in auxiliary_losses(
        policy, states=states.float(), extras=extras, targets=batch.targets, aids=aids
    ).items():
        loss = loss + weight * aux_loss
        stats[name] = aux_loss.detach()
    return loss, stats


def ppo_update(
    policy: ActorCritic,
    optimizer: torch.optim.Optimizer,
    rollout: Rollout,
    *,
    advantages: torch.Tensor,
    returns: torch.Tensor,
    cfg: PPOConfig,
    aids: AidsConfig,
    clip_coef: float,
    scaler: torch.amp.GradScaler | None = None,
    amp_mode: str = "off",
    sync_gradients: Callable[[nn.Module], None] | None = None,
    generator: torch.Generator | None = None,
) -> dict[str, float]:
    """``cfg.epochs`` passes over the rollout in minibatches of whole sequences; returns mean stats."""
    totals: dict[str, torch.Tensor] = {}
    count = 0
    for _ in range(cfg.epochs):
        for batch in rollout.minibatches(
            advantages=advantages,
            returns=returns,
            sequence_length=cfg.sequence_length or rollout.num_steps,
            num_minibatches=cfg.num_minibatches,
            generator=generator,
        ):
            loss, stats = minibatch_loss(
                policy, batch, cfg=cfg, aids=aids, clip_coef=clip_coef, amp_mode=amp_mode
            )
            optimizer.zero_grad(set_to_none=True)
            if scaler is not None:
                scaler.scale(loss).backward()
                scaler.unscale_(optimizer)
            else:
                loss.backward()
            if sync_gradients is not None:
                sync_gradients(policy)
            stats["grad_norm"] = nn.utils.clip_grad_norm_(policy.parameters(), cfg.max_grad_norm)
            if scaler is not None:
                scaler.step(optimizer)
                scaler.update()
            else:
                optimizer.step()
            stats["loss"] = loss.detach()
            for k, v in stats.items():
                totals[k] = totals.get(k, 0.0) + v.detach().float()
            count += 1
    # One device→host transfer for all stats (a float() per stat per minibatch syncs a GPU each time).
    names = list(totals)
    values = torch.stack([totals[k] for k in names]).cpu().tolist()
    return {k: v / count for k, v in zip(names, values, strict=True)}


def explained_variance(values: torch.Tensor, returns: torch.Tensor) -> float:
    """1 − Var[R − V] / Var[R] (NaN when returns are constant)."""
    var = returns.var()
    return float("nan") if var == 0 else float(1 - (returns - values).var() / var)
