"""avsim: audio-visual navigation simulator.

The simulation runs in Rust (``avsim._native``); this package holds the Python surface only:
the native classes and functions re-exported, Gymnasium environments, and visualisation.

Importing ``avsim`` registers the Gymnasium ids ``avsim/AudioGoal-v0``, ``avsim/AudioPointGoal-v0``
and ``avsim/AudioGoalWaypoint-v0`` (AV-WaN's waypoint actions on its maps: ``Discrete(81)``), all
with ``entry_point`` and ``vector_entry_point``.
"""

import gymnasium

from avsim import _native
from avsim._native import *  # noqa: F403  (the native module's __all__ lists its public names)
from avsim.env import AudioGoalEnv
from avsim.vector_env import AudioGoalVectorEnv

__version__: str = _native.__version__
__all__ = [*_native.__all__, "AudioGoalEnv", "AudioGoalVectorEnv"]

for _env_id, _kwargs in (
    ("avsim/AudioGoal-v0", {"task": "audiogoal"}),
    ("avsim/AudioPointGoal-v0", {"task": "audiopointgoal"}),
    ("avsim/AudioGoalWaypoint-v0", {"task": "audiogoal", "waypoints": True}),
):
    if _env_id not in gymnasium.registry:
        gymnasium.register(
            id=_env_id,
            entry_point="avsim.env:AudioGoalEnv",
            vector_entry_point="avsim.vector_env:AudioGoalVectorEnv",
            kwargs=_kwargs,
        )
