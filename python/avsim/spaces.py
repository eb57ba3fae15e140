"""Gymnasium spaces built from the native batch contract, so that Rust stays the one source of truth:
the observation space from ``BatchEnv.field_specs`` and the action space from ``ACTION_NAMES``."""

from __future__ import annotations

from collections.abc import Iterable, Mapping
from typing import Any

import numpy as np
from gymnasium import spaces

from avsim import _native

#: Action names in number order: action ``i`` is ``ACTION_NAMES[i]`` (from the native action spec).
ACTION_NAMES: tuple[str, ...] = tuple(_native.ACTION_NAMES)
#: Action ids by name, e.g. ``ACTIONS["STOP"] == 0``.
ACTIONS: dict[str, int] = {name: i for i, name in enumerate(ACTION_NAMES)}
STOP, MOVE_FORWARD, TURN_LEFT, TURN_RIGHT = (
    ACTIONS[name] for name in ("STOP", "MOVE_FORWARD", "TURN_LEFT", "TURN_RIGHT")
)


def observation_fields(field_specs: Iterable[Mapping[str, Any]]) -> list[Mapping[str, Any]]:
    """The rows of ``BatchEnv.field_specs`` that are observations (not their ``final_`` twins)."""
    return [f for f in field_specs if f["role"] == "observation" and not f["final"]]


def observation_space(field_specs: Iterable[Mapping[str, Any]]) -> spaces.Dict:
    """One env's observation space: a ``Box`` per observation row of ``BatchEnv.field_specs``."""
    entries: dict[str, spaces.Space[Any]] = {}
    for f in observation_fields(field_specs):
        entries[f["key"]] = spaces.Box(
            low=f["low"], high=f["high"], shape=tuple(f["shape"]), dtype=np.dtype(f["dtype"])
        )
    return spaces.Dict(entries)


def action_space(num_actions: int = len(ACTION_NAMES)) -> spaces.Discrete:
    """``Discrete(num_actions)``: by default STOP, MOVE_FORWARD, TURN_LEFT, TURN_RIGHT; a waypoint
    env passes ``BatchEnv.num_actions`` (81 cells of the action map, 40 = STOP)."""
    return spaces.Discrete(num_actions)
