"""The one place that builds the vector environment (so tests can swap in a fake by ``env.id``).

The config's ``[env]`` keyword arguments go to ``gymnasium.make_vec`` unchanged; the learner adds
only what it decides itself (docs/ARCHITECTURE.md, "The learner"): the seed, SAME_STEP autoreset,
and, for a run or an evaluation that needs them, the split, the sound setting and the infos its
learning aids or agents read.
"""

from __future__ import annotations

import os
from collections.abc import Mapping
from typing import TYPE_CHECKING, Any

import gymnasium
import numpy as np

if TYPE_CHECKING:
    from dmtf.config import Config

RANK_SEED_STRIDE = 10_000
"""Env seed offset between distributed ranks (rank r uses ``seed + r · RANK_SEED_STRIDE``)."""


def env_kwargs(
    cfg: Config,
    *,
    rank: int = 0,
    split: str | None = None,
    sounds: str | None = None,
    extra: Mapping[str, Any] | None = None,
) -> dict[str, Any]:
    """The keyword arguments passed to the env constructor: ``cfg.env.kwargs`` (a leading ``~`` of
    a string expanded to the home folder), the rank's seed, SAME_STEP autoreset (the one path
    :mod:`dmtf.rollout` and :mod:`dmtf.evaluate` implement), and the arguments given here, which
    replace the config's: ``split``, ``sounds`` (None keeps the config's) and ``extra``, the settings
    a run or an evaluation adds (the privileged infos of learning aids or agents, e.g.
    ``{"oracle_actions": True}``)."""
    kwargs = {
        k: os.path.expanduser(v) if isinstance(v, str) and v.startswith("~") else v
        for k, v in cfg.env.kwargs.items()
    }
    learner = {"split": split, "sounds": sounds}
    kwargs.update({k: v for k, v in learner.items() if v is not None})
    kwargs.update(extra or {})
    return {**kwargs, "seed": cfg.train.seed + rank * RANK_SEED_STRIDE, "autoreset_mode": "same_step"}


def make_vector_env(
    cfg: Config,
    *,
    rank: int = 0,
    num_envs: int | None = None,
    split: str | None = None,
    sounds: str | None = None,
    extra: Mapping[str, Any] | None = None,
) -> gymnasium.vector.VectorEnv:
    """``gymnasium.make_vec(cfg.env.id, ...)`` with :func:`env_kwargs` (SAME_STEP autoreset).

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
    kwargs = env_kwargs(cfg, rank=rank, split=split, sounds=sounds, extra=extra)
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
    """The statistics of the episodes that ended this step (every key of ``infos["episode"]``
    except Gymnasium's ``_key`` masks) and their env mask, or None.

    In SAME_STEP mode they arrive inside ``infos["final_info"]``, because the top-level infos
    already describe the new episode.
    """
    final = infos.get("final_info")
    if isinstance(final, dict) and "episode" in final:
        episode = {k: v for k, v in final["episode"].items() if not k.startswith("_")}
        everyone = np.ones(len(next(iter(episode.values()))), bool)
        return episode, np.asarray(final.get("_episode", everyone))
    return None
