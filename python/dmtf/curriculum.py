"""A distance curriculum: episodes start near the goal, and the start–goal range widens as the
training success rate rises, until episodes follow SoundSpaces' own distribution.

Stage k draws start nodes at a geodesic distance in ``[min_m, max_distances_m[k]]`` from the goal
(through the env's ``set_distance_range``); the stage after the last restores the env's default
filter. The curriculum moves on when the success rate of the last ``window`` episodes *finished in
the current stage* reaches ``threshold``; episodes that began in an earlier stage do not count.
"""

from __future__ import annotations

import itertools
from collections import deque
from collections.abc import Sequence


class DistanceCurriculum:
    """The stage bookkeeping; :meth:`apply` pushes the current range to an env."""

    def __init__(
        self, max_distances_m: Sequence[float], *, min_m: float, threshold: float, window: int
    ) -> None:
        if any(b <= a for a, b in itertools.pairwise(max_distances_m)):
            raise ValueError(f"curriculum distances must increase, got {list(max_distances_m)}")
        if any(d < min_m for d in max_distances_m):
            raise ValueError(f"curriculum distances {list(max_distances_m)} must be ≥ min_m = {min_m}")
        self.max_distances_m, self.min_m = tuple(max_distances_m), min_m
        self.threshold, self.window = threshold, window
        self.stage = 0
        self._successes: deque[float] = deque(maxlen=window)

    @property
    def finished(self) -> bool:
        """True once episodes follow the env's default distribution."""
        return self.stage >= len(self.max_distances_m)

    @property
    def distance_range(self) -> tuple[float, float] | None:
        """(min_m, max_m) of the current stage, or None after the last."""
        return None if self.finished else (self.min_m, self.max_distances_m[self.stage])

    def record(self, success: float, started_in_stage: int) -> bool:
        """Count one finished episode that began in stage ``started_in_stage`` (ignored unless that
        is the current stage); returns True when this moved the curriculum to a new stage."""
        if self.finished or started_in_stage != self.stage:
            return False
        self._successes.append(float(success))
        full = len(self._successes) == self.window
        if full and sum(self._successes) / self.window >= self.threshold:
            self.stage += 1
            self._successes.clear()
            return True
        return False

    def apply(self, env) -> None:
        """Set the env's start–goal range to the current stage's."""
        setter = getattr(env, "set_distance_range", None) or getattr(
            env.unwrapped, "set_distance_range", None
        )
        if setter is None:
            raise RuntimeError(
                f"the curriculum needs an env with set_distance_range(); {type(env).__name__} has none"
            )
        if self.distance_range is None:
            setter()
        else:
            setter(*self.distance_range)

    def state_dict(self) -> dict[str, object]:
        """What a checkpoint stores to resume the curriculum."""
        return {"stage": self.stage, "successes": list(self._successes)}

    def load_state_dict(self, state: dict[str, object]) -> None:
        """Restore :meth:`state_dict`."""
        self.stage = int(state["stage"])  # type: ignore[arg-type]
        self._successes = deque((float(s) for s in state["successes"]), maxlen=self.window)  # type: ignore[union-attr]
