"""``AudioGoalVectorEnv``: a Gymnasium ``VectorEnv`` over the native ``BatchEnv``.

The native side owns the simulation and writes every step into preallocated numpy buffers; this
class only turns those buffers into Gymnasium's return values (observations, rewards, batched infos
with ``_key`` masks) without copying the observations unless asked to (``copy=True``). Which
buffers are observations, infos or episode statistics comes from the native batch contract
(``BatchEnv.field_specs``), so a field added there reaches Python with no edit here.
"""

from __future__ import annotations

from typing import Any, ClassVar

import numpy as np
import numpy.typing as npt
from gymnasium import spaces
from gymnasium.vector import AutoresetMode, VectorEnv
from gymnasium.vector.utils import batch_space

from avsim import _native
from avsim.spaces import action_space, observation_fields, observation_space


def info_dtype(field: dict[str, Any]) -> np.dtype[Any]:
    """The dtype of a field in batched infos: what ``SyncVectorEnv`` makes of a single env's value.

    A single env reports a scalar as a Python ``float`` / ``int`` / ``bool`` (batched as float64 /
    int64 / bool) and an array as itself (batched with its own dtype).
    """
    dtype = np.dtype(field["dtype"])
    if len(field["shape"]) > 0:
        return dtype
    return np.dtype({"f": np.float64, "i": np.int64, "u": np.int64, "b": np.bool_}[dtype.kind])


#: Names of the autoreset modes as the native side spells them.
NATIVE_MODE_NAMES = {
    AutoresetMode.NEXT_STEP: "next_step",
    AutoresetMode.SAME_STEP: "same_step",
    AutoresetMode.DISABLED: "disabled",
}


def _mode(value: str | AutoresetMode) -> AutoresetMode:
    if isinstance(value, AutoresetMode):
        return value
    for mode, name in NATIVE_MODE_NAMES.items():
        if value in (name, mode.value, mode.name):
            return mode
    valid = ", ".join(NATIVE_MODE_NAMES.values())
    raise ValueError(f"unknown autoreset_mode {value!r}: expected one of {valid}")


class AudioGoalVectorEnv(VectorEnv):
    """``num_envs`` AudioGoal (or AudioPointGoal) environments stepped in parallel in Rust.

    Keyword arguments other than those below configure the task and go to the native ``BatchEnv``:
    any of ``avsim.CONFIG_KEYS`` (``preset``, ``split``, ``sounds``, ``sensors``, ``sample_rate``, …).
    ``goal_info=True`` adds ``infos["goal_vector"]`` (num_envs, 2): the goal's distance (m) and angle
    (rad, positive to the left) from the agent — privileged ground truth for auxiliary losses, not an
    observation.

    Args:
        num_envs: number of parallel environments.
        task: ``"audiogoal"`` or ``"audiopointgoal"`` (adds the ``pointgoal`` observation).
        autoreset_mode: Gymnasium's ``next_step`` (default), ``same_step`` or ``disabled``.
        copy: return copies of the observation buffers instead of views that the next step overwrites.
        render_mode: ``"rgb_array"`` to enable :meth:`render`.
    """

    metadata: ClassVar[dict[str, Any]] = {
        "render_modes": ["rgb_array"],
        "autoreset_mode": AutoresetMode.NEXT_STEP,
    }

    def __init__(
        self,
        num_envs: int = 1,
        *,
        task: str = "audiogoal",
        autoreset_mode: str | AutoresetMode = AutoresetMode.NEXT_STEP,
        copy: bool = False,
        render_mode: str | None = None,
        **config: Any,
    ) -> None:
        if render_mode not in (None, "rgb_array"):
            raise ValueError(f"unknown render_mode {render_mode!r}: expected None or 'rgb_array'")
        mode = _mode(autoreset_mode)
        native_config = {**config, "task": task, "autoreset_mode": NATIVE_MODE_NAMES[mode]}
        self._native = _native.BatchEnv(num_envs, native_config)
        self.num_envs = num_envs
        self.autoreset_mode = mode
        self.metadata = {**type(self).metadata, "autoreset_mode": mode}
        self.render_mode = render_mode
        self.copy = copy
        #: The batch contract of this configuration (see ``BatchEnv.field_specs``).
        self.field_specs: list[dict[str, Any]] = self._native.field_specs
        self.single_observation_space = observation_space(self.field_specs)
        self.observation_space = batch_space(self.single_observation_space, num_envs)
        self.single_action_space = action_space(self._native.num_actions)
        self.action_space = spaces.MultiDiscrete(np.full(num_envs, self._native.num_actions))
        self._buffers: dict[str, np.ndarray] = self._native.buffers
        self._obs_keys = [f["key"] for f in observation_fields(self.field_specs)]
        self._final_obs = {
            f["key"]: f["name"] for f in self.field_specs if f["role"] == "observation" and f["final"]
        }
        self._infos = [f for f in self.field_specs if f["role"] == "info" and not f["final"]]
        self._final_infos = [f for f in self.field_specs if f["role"] == "info" and f["final"]]
        self._episode = [f for f in self.field_specs if f["role"] == "episode"]
        self._closed = False

    # ------------------------------------------------------------------ Gymnasium API

    def reset(
        self, *, seed: int | list[int] | None = None, options: dict[str, Any] | None = None
    ) -> tuple[dict[str, np.ndarray], dict[str, Any]]:
        """Resets every env (or those in ``options["reset_mask"]``, DISABLED mode only).

        ``seed`` may be one int (env ``i`` gets ``seed + i``, as Gymnasium's vector envs do) or a list.
        """
        self._check_open()
        mask = None if options is None else options.get("reset_mask")
        if mask is not None:
            mask = np.asarray(mask)
            if mask.dtype != np.bool_ or mask.shape != (self.num_envs,):
                raise ValueError(f"reset_mask must be a bool array of shape ({self.num_envs},), got {mask!r}")
        if isinstance(seed, (list, tuple)):
            seeds = [int(s) for s in seed]
            if len(seeds) != self.num_envs:
                raise ValueError(f"got {len(seeds)} seeds for {self.num_envs} envs")
        elif seed is None:
            seeds = None
        else:
            seeds = [int(seed) + i for i in range(self.num_envs)]
        self._native.reset(seeds, None if mask is None else [bool(m) for m in mask])
        infos = self._step_infos(reset=True)
        if mask is not None:
            # As SyncVectorEnv: only the envs that were reset report an info.
            for key in [k for k in infos if not k.startswith("_")]:
                rows = mask.reshape(-1, *([1] * (infos[key].ndim - 1)))
                infos[key] = np.where(rows, infos[key], 0).astype(infos[key].dtype)
                infos["_" + key] = mask.copy()
        return self._observations(), infos

    def step(
        self, actions: npt.ArrayLike
    ) -> tuple[dict[str, np.ndarray], np.ndarray, np.ndarray, np.ndarray, dict[str, Any]]:
        """Steps every env with ``actions`` (ints in 0..4, shape ``(num_envs,)``)."""
        self._check_open()
        actions = np.asarray(actions)
        if actions.dtype.kind not in "iu":
            raise ValueError(f"actions must be integers, got dtype {actions.dtype} ({actions!r})")
        self._native.step(actions.astype(np.int64, copy=False))
        b = self._buffers
        infos = self._step_infos(reset=False)
        return (
            self._observations(),
            b["reward"].astype(np.float64),
            b["terminated"].copy(),
            b["truncated"].copy(),
            infos,
        )

    def render(self) -> tuple[np.ndarray, ...] | None:
        """One RGB frame per env: the first-person view beside a top-down map with the path so far."""
        if self.render_mode is None:
            return None
        self._check_open()
        from avsim.frames import env_frame  # PIL is imported only when frames are drawn

        return tuple(env_frame(self._native, i) for i in range(self.num_envs))

    def close_extras(self, **kwargs: Any) -> None:
        """Releases the native environments; any later call raises ``RuntimeError``."""
        if not self._closed:
            self._native.close()
            self._closed = True

    # ------------------------------------------------------------------ extras

    def set_distance_range(self, min_m: float | None = None, max_m: float | None = None) -> None:
        """Episodes from each env's next reset on start ``min_m``–``max_m`` metres (geodesic) from
        the goal: a distance curriculum. With no arguments SoundSpaces' filter is back."""
        self._check_open()
        if (min_m is None) != (max_m is None):
            raise ValueError(f"give both min_m and max_m or neither, got min_m={min_m!r}, max_m={max_m!r}")
        self._native.set_distance_range(None if min_m is None else (float(min_m), float(max_m)))

    def episodes(self) -> list[dict[str, Any]]:
        """The current episode of each env (scene, start, goal, sound, geodesic distance, …)."""
        self._check_open()
        return self._native.current_episodes()

    def map_data(self, i: int) -> tuple[np.ndarray, list[tuple[int, int]], int]:
        """What a top-down map of env ``i`` needs: its navigation-node positions (N, 3) float32
        metres, its trajectory so far as (node, heading) pairs, and the goal node."""
        self._check_open()
        positions, trajectory, goal = self._native.map_data(i)
        return np.asarray(positions, dtype=np.float32), trajectory, goal

    @property
    def positions(self) -> np.ndarray:
        """Each env's agent floor position, (num_envs, 3) float32 metres."""
        self._check_open()
        return np.asarray(self._native.agent_and_goal_positions()[0], dtype=np.float32)

    @property
    def goal_positions(self) -> np.ndarray:
        """Each env's goal (the node under the sound source), (num_envs, 3) float32 metres."""
        self._check_open()
        return np.asarray(self._native.agent_and_goal_positions()[1], dtype=np.float32)

    # ------------------------------------------------------------------ plumbing

    def _check_open(self) -> None:
        if self._closed:
            raise RuntimeError("AudioGoalVectorEnv is closed")

    def _observations(self) -> dict[str, np.ndarray]:
        b = self._buffers
        if self.copy:
            return {k: b[k].copy() for k in self._obs_keys}
        return {k: b[k] for k in self._obs_keys}

    def _step_infos(self, *, reset: bool) -> dict[str, Any]:
        """Batched infos with the same layout as ``SyncVectorEnv`` over :class:`AudioGoalEnv`."""
        b = self._buffers
        n = self.num_envs
        everyone = np.ones(n, dtype=bool)
        infos: dict[str, Any] = {}
        for f in self._infos:
            infos[f["key"]] = b[f["name"]].astype(info_dtype(f))
            infos["_" + f["key"]] = everyone.copy()
        if reset:
            return infos
        done = b["episode_done"].copy()
        if not done.any():
            return infos
        episode = _masked(b, self._episode, done)
        if self.autoreset_mode == AutoresetMode.SAME_STEP:
            # As SyncVectorEnv: the finished episode's last observation and info move to final_*,
            # while the top-level entries describe the first step of the new episode.
            final_obs = np.full(n, None, dtype=object)
            final_info = _masked(b, self._final_infos, done)
            final_info["episode"] = episode
            final_info["_episode"] = done.copy()
            final = {k: b[name].copy() for k, name in self._final_obs.items()}
            for i in np.flatnonzero(done):
                final_obs[i] = {k: v[i] for k, v in final.items()}
            infos["final_obs"] = final_obs
            infos["_final_obs"] = done.copy()
            infos["final_info"] = final_info
            infos["_final_info"] = done.copy()
        else:
            infos["episode"] = episode
            infos["_episode"] = done
        return infos


def _masked(
    b: dict[str, np.ndarray], fields: list[dict[str, Any]], done: np.ndarray
) -> dict[str, np.ndarray]:
    """The ``fields`` of the envs in ``done`` (zero elsewhere), each with its ``_key`` mask."""
    out: dict[str, np.ndarray] = {}
    for f in fields:
        values = b[f["name"]]
        rows = done.reshape(-1, *([1] * (values.ndim - 1)))
        out[f["key"]] = np.where(rows, values, 0).astype(info_dtype(f))
        out["_" + f["key"]] = done.copy()
    return out
