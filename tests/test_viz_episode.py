"""``python -m avsim.viz episode`` writes a trajectory map and an animated GIF."""

from __future__ import annotations

from pathlib import Path

import numpy as np
from PIL import Image

from viz_cli import run_viz


def test_viz_episode_writes_trajectory_and_gif(tmp_path: Path) -> None:
    result = run_viz("episode", "--agent", "oracle", "--size", "64", "--out", str(tmp_path))
    assert "success=True" in result.stdout, result.stdout
    gif = Image.open(tmp_path / "episode.gif")
    assert gif.n_frames > 2 and gif.size == (96, 64)
    world_map = np.asarray(Image.open(tmp_path / "trajectory.png").convert("RGB"))
    red_path = (world_map[..., 0] > 200) & (world_map[..., 1] < 100)
    assert red_path.sum() > 50, "the path is drawn"
