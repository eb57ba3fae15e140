"""Fixtures shared by the simulator's tests. Nothing in this folder imports torch: it runs where only
avsim, Gymnasium and the reference libraries are installed."""

from __future__ import annotations

from collections.abc import Callable

import pytest


@pytest.fixture
def reference_room() -> Callable[..., tuple]:
    """``reference_room(size, alpha, source, receiver, sample_rate)`` → (RIR, seconds): the same
    shoebox in pyroomacoustics (``tests/helpers/reference_acoustics.py``); skips without it."""
    pytest.importorskip("pyroomacoustics")
    from reference_acoustics import pyroomacoustics_rir

    return pyroomacoustics_rir
