"""The one place that builds the vector environment (so tests can swap in a fake by ``env.id``)."""

from __future__ import annotations

import os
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
    goal_info: bool = False,
) -> dict[str, Any]:
    """The keyword arguments passed to the env constructor (always SAME_STEP autoreset: the one
    path :mod:`dmtf.rollout` and :mod:`dmtf.evaluate` implement)."""
    e = cfg.env
    optional = {
        "max_steps": e.max_steps,
        "num_scenes": e.num_scenes,
        "sources_per_scene": e.sources_per_scene,
        "success_distance_m": e.success_distance_m,
    }
    return {
        **{k: v for k, v in optional.items() if v > 0},
        "preset": e.preset,
        "split": split or e.split,
        "sounds": sounds or e.sounds,
        "sensors": tuple(e.sensors),
        "sample_rate": e.sample_rate,
        "width": e.width,
        "height": e.height,
        "seed": cfg.train.seed + rank * RANK_SEED_STRIDE,
        "oracle_actions": e.oracle_actions if oracle_actions is None else oracle_actions,
        "autoreset_mode": "same_step",
        **({"goal_info": True} if goal_info else {}),
        **({"sound_dir": e.sound_dir} if e.sound_dir else {}),
        **({"data_root": e.data_root} if e.data_root else {}),
        **({"cache_dir": os.path.expanduser(e.cache_dir)} if e.cache_dir else {}),
    }


def make_vector_env(
    cfg: Config,
    *,
    rank: int = 0,
    num_envs: int | None = None,
    split: str | None = None,
    sounds: str | None = None,
    oracle_actions: bool | None = None,
    goal_info: bool = False,
) -> gymnasium.vector.VectorEnv:
    """``gymnasium.make_vec(cfg.env.id, ...)`` with the config's env kwargs (SAME_STEP autoreset).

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
    kwargs = env_kwargs(
        cfg, rank=rank, split=split, sounds=sounds, oracle_actions=oracle_actions, goal_info=goal_info
    )
    env = gymnasium.make_vec(
        cfg.env.id, num_envs=num_envs or cfg.env.num_envs, vectorization_mode="vector_entry_point", **kwargs
    )
    require_same_step(env)
    return env


def require_same_step(env: gymnasium.vector.VectorEnv) -> None:
    """RuntimeError unless ``env`` autoresets in Gymnasium's SAME_STEP mode."""
    mode = getattr(env, "autoreset_mode", None) or env.metadata.get("autoreset_mode", "NextStep")
    name = str(getattr(mode, "value", mode)).replace("_", "").lower()
    if name != "samestep":
        raise RuntimeError(f"the env autoresets in {name!r} mode; dmtf needs Gymnasium's SAME_STEP")


def finished_episodes(infos: dict[str, Any]) -> tuple[dict[str, np.ndarray], np.ndarray] | None:
    """The statistics of the episodes that ended this step and their env mask, or None.

    In SAME_STEP mode they arrive inside ``infos["final_info"]``, because the top-level infos
    already describe the new episode.
    """
    final = infos.get("final_info")
    if isinstance(final, dict) and "episode" in final:
        episode = final["episode"]
        everyone = np.ones(len(next(iter(episode.values()))), bool)
        return episode, np.asarray(final.get("_episode", everyone))
    return None
