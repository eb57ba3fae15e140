"""``AudioGoalEnv``: one AudioGoal environment as a ``gymnasium.Env``.

A batch of one native environment with autoreset disabled; observations are copied, so what
``step`` returns stays valid after the next step.
"""

from __future__ import annotations

from typing import Any, ClassVar

import gymnasium
import numpy as np
from gymnasium.vector import AutoresetMode

from avsim.vector_env import AudioGoalVectorEnv


class AudioGoalEnv(gymnasium.Env[dict[str, np.ndarray], int]):
    """SoundSpaces-1.0 AudioGoal: walk to the sound source and call STOP.

    Keyword arguments configure the task as for :class:`avsim.AudioGoalVectorEnv` (any of
    ``avsim.CONFIG_KEYS``).

    ``frameskip`` is accepted as 1 (what wrappers such as TorchRL's ``GymEnv`` pass to every env);
    any other value raises the ``TypeError`` of an unknown keyword, which tells those wrappers to
    repeat actions themselves.
    """

    metadata: ClassVar[dict[str, Any]] = {"render_modes": ["rgb_array"], "render_fps": 4}

    def __init__(
        self,
        *,
        task: str = "audiogoal",
        render_mode: str | None = None,
        frameskip: int | None = None,
        **config: Any,
    ) -> None:
        if frameskip not in (None, 1):
            raise TypeError(
                f"AudioGoalEnv.__init__() got an unexpected keyword argument 'frameskip' = {frameskip!r}: "
                "avsim does not repeat actions (1 is accepted); repeat them in a wrapper"
            )
        self._batch = AudioGoalVectorEnv(
            1, task=task, autoreset_mode=AutoresetMode.DISABLED, copy=True, render_mode=render_mode, **config
        )
        self.render_mode = render_mode
        self.observation_space = self._batch.single_observation_space
        self.action_space = self._batch.single_action_space
        self._needs_reset = True

    def reset(
        self, *, seed: int | None = None, options: dict[str, Any] | None = None
    ) -> tuple[dict[str, np.ndarray], dict[str, Any]]:
        """Starts the next episode (the first of the stream of ``seed`` when given)."""
        super().reset(seed=seed)
        obs, infos = self._batch.reset(seed=seed)
        self._needs_reset = False
        return _first(obs), _single_info(infos)

    def step(self, action: int) -> tuple[dict[str, np.ndarray], float, bool, bool, dict[str, Any]]:
        """Takes one action: 0 STOP, 1 MOVE_FORWARD, 2 TURN_LEFT, 3 TURN_RIGHT; with ``waypoints``, a
        cell of the 9 × 9 action map (40 = STOP) that the planner walks to in low-level steps."""
        if self._needs_reset:
            raise RuntimeError("call reset() before step() (the episode has ended or never started)")
        scalar_array = isinstance(action, np.ndarray) and action.shape == ()
        if not self.action_space.contains(action) and not scalar_array:
            raise ValueError(f"invalid action {action!r}: expected an int in 0..{self.action_space.n - 1}")
        obs, reward, terminated, truncated, infos = self._batch.step(np.array([action], dtype=np.int64))
        done = bool(terminated[0] or truncated[0])
        self._needs_reset = done
        info = _single_info(infos)
        if done:
            info["episode"] = _single_info(infos["episode"])
        return _first(obs), float(reward[0]), bool(terminated[0]), bool(truncated[0]), info

    def render(self) -> np.ndarray | None:  # type: ignore[override]
        """The first-person RGB view beside a top-down map with the path so far."""
        frames = self._batch.render()
        return None if frames is None else frames[0]

    def close(self) -> None:
        self._batch.close()

    def map_data(self) -> tuple[np.ndarray, list[tuple[int, int]], int]:
        """Node positions (N, 3) float32 metres, the trajectory so far as (node, heading) pairs, and
        the goal node: what a top-down map of the episode needs."""
        return self._batch.map_data(0)

    def episode(self) -> dict[str, Any]:
        """The current episode (scene, start node and heading, goal node, sound, …)."""
        return self._batch.episodes()[0]


def _first(obs: dict[str, np.ndarray]) -> dict[str, np.ndarray]:
    return {k: v[0] for k, v in obs.items()}


def _single_info(infos: dict[str, Any]) -> dict[str, Any]:
    """Env 0's entries of batched infos (``_key`` masks dropped): scalars as Python numbers, arrays
    as arrays, which is what ``SyncVectorEnv`` batches back into the same layout."""
    info: dict[str, Any] = {}
    for key, values in infos.items():
        if key.startswith("_") or not isinstance(values, np.ndarray):
            continue
        value = values[0]
        info[key] = value.item() if np.ndim(value) == 0 else value.copy()
    return info
