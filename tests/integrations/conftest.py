"""Fixtures shared by the tests of avsim with other libraries (Stable-Baselines3, TorchRL, CleanRL)."""

from __future__ import annotations

from collections.abc import Iterator
from typing import Any

import pytest


@pytest.fixture
def small_env() -> dict[str, Any]:
    """Env keyword arguments for quick runs: 16 px images, one scene with two sources, 20-step episodes."""
    return {"width": 16, "height": 16, "num_scenes": 1, "sources_per_scene": 2, "max_steps": 20}


@pytest.fixture
def one_torch_thread() -> Iterator[None]:
    """Tiny networks train fastest on one thread (and do not fight avsim's threads for the cores)."""
    import torch

    threads = torch.get_num_threads()
    torch.set_num_threads(1)
    yield
    torch.set_num_threads(threads)
