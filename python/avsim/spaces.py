"""Gymnasium spaces built from the native observation spec, so Rust stays the one source of truth."""

from __future__ import annotations

from typing import Any

import numpy as np
from gymnasium import spaces

#: Action ids (DESIGN §4).
STOP, MOVE_FORWARD, TURN_LEFT, TURN_RIGHT = 0, 1, 2, 3
ACTION_NAMES = ("STOP", "MOVE_FORWARD", "TURN_LEFT", "TURN_RIGHT")


def observation_space(spec: dict[str, tuple[tuple[int, ...], str, float, float]]) -> spaces.Dict:
    """One env's observation space from ``BatchEnv.observation_spec``: name → (shape, dtype, low, high)."""
    entries: dict[str, spaces.Space[Any]] = {}
    for name, (shape, dtype, low, high) in spec.items():
        entries[name] = spaces.Box(low=low, high=high, shape=tuple(shape), dtype=np.dtype(dtype))
    return spaces.Dict(entries)


def action_space() -> spaces.Discrete:
    """``Discrete(4)``: STOP, MOVE_FORWARD, TURN_LEFT, TURN_RIGHT."""
    return spaces.Discrete(4)
