"""Raw Gymnasium vector loops, CleanRL style: the native vector env and its finished episodes.

A CleanRL-style loop steps a ``gymnasium.vector.VectorEnv`` itself. With SAME_STEP autoreset (the
default here) every step's observation is the one to act on, the last observation of an episode
that ended is ``infos["final_obs"][i]`` (to bootstrap a truncated episode's value), and that
episode's statistics are in ``infos["final_info"]["episode"]``; :func:`finished_episodes` reads
them in any autoreset mode. ::

    import numpy as np
    from avsim.integrations.cleanrl import finished_episodes, make_envs

    envs = make_envs(8, width=64, height=64)
    obs, _ = envs.reset(seed=1)
    for step in range(1000):
        actions = np.random.randint(0, 4, size=envs.num_envs)  # your policy here
        obs, rewards, terminations, truncations, infos = envs.step(actions)
        if (ended := finished_episodes(infos)) is not None:
            stats, mask = ended
            print("return", stats["r"][mask], "success", stats["success"][mask])

avsim reports its own episode statistics (``r`` and ``l`` as Gymnasium's
``RecordEpisodeStatistics`` does, plus ``success``, ``spl``, ``sna``, ``distance_to_goal``,
``num_actions``, ``collisions``), so that wrapper is not needed; it works over SAME_STEP envs, while
over NEXT_STEP envs give it another ``stats_key`` (avsim's ``infos["episode"]`` is already there).
"""

from __future__ import annotations

from typing import Any

import numpy as np
from gymnasium.vector import AutoresetMode

from avsim.vector_env import AudioGoalVectorEnv


def make_envs(
    num_envs: int,
    *,
    task: str = "audiogoal",
    autoreset_mode: str | AutoresetMode = AutoresetMode.SAME_STEP,
    **config: Any,
) -> AudioGoalVectorEnv:
    """``num_envs`` envs stepped in Rust as one ``VectorEnv`` (the same as ``gymnasium.make_vec(
    "avsim/AudioGoal-v0", num_envs, vectorization_mode="vector_entry_point", ...)``), SAME_STEP
    autoreset unless told otherwise; ``config`` as for :class:`avsim.AudioGoalVectorEnv`."""
    return AudioGoalVectorEnv(num_envs, task=task, autoreset_mode=autoreset_mode, **config)


def finished_episodes(infos: dict[str, Any]) -> tuple[dict[str, np.ndarray], np.ndarray] | None:
    """The statistics of the episodes that ended this step and the mask of their envs, or None.

    Each statistic is an array over the envs (zero where the mask is False). SAME_STEP envs report
    them inside ``infos["final_info"]``, NEXT_STEP and DISABLED envs at the top level.
    """
    final = infos.get("final_info")
    source = final if isinstance(final, dict) and "episode" in final else infos
    episode = source.get("episode")
    if not isinstance(episode, dict) or not episode:
        return None
    mask = source.get("_episode")
    if mask is None:
        mask = np.ones(len(next(iter(episode.values()))), dtype=bool)
    return {k: v for k, v in episode.items() if not k.startswith("_")}, np.asarray(mask, dtype=bool)
