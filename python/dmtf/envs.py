"""The one place that builds the vector environment (so tests can swap in a fake by ``env.id``)."""

from __future__ import annotations

from typing import Any

import gymnasium
import numpy as np

from dmtf.config import Config

RANK_SEED_STRIDE = 10_000
"""Env seed offset between distributed ranks (rank r uses ``seed + r · RANK_SEED_STRIDE``)."""


def env_kwargs(
    cfg: Config,
    *,
    rank: int = 0,
    split: str | None = None,
    sounds: str | None = None,
    oracle_actions: bool | None = None,
) -> dict[str, Any]:
    """The keyword arguments passed to the env constructor (DESIGN.md §4, §7)."""
    e = cfg.env
    return {
        "preset": e.preset,
        "split": split or e.split,
        "sounds": sounds or e.sounds,
        "sensors": tuple(e.sensors),
        "sample_rate": e.sample_rate,
        "width": e.width,
        "height": e.height,
        "seed": cfg.train.seed + rank * RANK_SEED_STRIDE,
        "oracle_actions": e.oracle_actions if oracle_actions is None else oracle_actions,
        "autoreset_mode": e.autoreset_mode,
    }


def make_vector_env(
    cfg: Config,
    *,
    rank: int = 0,
    num_envs: int | None = None,
    split: str | None = None,
    sounds: str | None = None,
    oracle_actions: bool | None = None,
) -> gymnasium.vector.VectorEnv:
    """``gymnasium.make_vec(cfg.env.id, ...)`` with the config's env kwargs.

    ``avsim/...`` ids import :mod:`avsim` first (it registers them); ``module:Id-v0`` ids make
    gymnasium import ``module``, which is how the tests register their fake env.
    """
    if cfg.env.id.startswith("avsim/"):
        try:
            import avsim  # noqa: F401  (registers avsim/AudioGoal-v0 and avsim/AudioPointGoal-v0)
        except ImportError as exc:
            raise ImportError(
                f"env.id {cfg.env.id!r} needs the avsim package with its native module "
                f"(run `maturin develop --release`): {exc}"
            ) from None
    kwargs = env_kwargs(cfg, rank=rank, split=split, sounds=sounds, oracle_actions=oracle_actions)
    return gymnasium.make_vec(
        cfg.env.id, num_envs=num_envs or cfg.env.num_envs, vectorization_mode="vector_entry_point", **kwargs
    )


def autoreset_mode_name(env: gymnasium.vector.VectorEnv) -> str:
    """The env's autoreset mode normalised to ``next_step`` / ``same_step`` / ``disabled``."""
    mode = getattr(env, "autoreset_mode", None) or env.metadata.get("autoreset_mode", "NextStep")
    text = str(getattr(mode, "value", mode)).replace("_", "").lower()
    return {"nextstep": "next_step", "samestep": "same_step", "disabled": "disabled"}.get(text, text)


def require_autoreset(env: gymnasium.vector.VectorEnv) -> str:
    """``same_step`` or ``next_step``; RuntimeError for envs that do not autoreset."""
    mode = autoreset_mode_name(env)
    if mode not in ("same_step", "next_step"):
        raise RuntimeError(
            f"the env autoresets in {mode!r} mode; dmtf needs 'same_step' (preferred) or 'next_step'"
        )
    return mode


def finished_episodes(infos: dict[str, Any]) -> tuple[dict[str, np.ndarray], np.ndarray] | None:
    """The statistics of the episodes that ended this step and their env mask, or None.

    Gymnasium's vector envs report them as ``infos["episode"]`` (NEXT_STEP) or, in SAME_STEP mode,
    inside ``infos["final_info"]`` because the top-level infos already describe the new episode.
    """
    for source in (infos.get("final_info"), infos):
        if isinstance(source, dict) and "episode" in source:
            episode = source["episode"]
            everyone = np.ones(len(next(iter(episode.values()))), bool)
            return episode, np.asarray(source.get("_episode", everyone))
    return None
