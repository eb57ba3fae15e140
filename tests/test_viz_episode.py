"""``python -m avsim.viz episode`` writes a trajectory map and an animated GIF."""

from __future__ import annotations

import subprocess
import sys
from pathlib import Path

import numpy as np
from PIL import Image


def test_viz_episode_writes_trajectory_and_gif(tmp_path: Path) -> None:
    result = subprocess.run(
        [
            sys.executable,
            "-m",
            "avsim.viz",
            "episode",
            "--agent",
            "oracle",
            "--size",
            "64",
            "--out",
            str(tmp_path),
        ],
        capture_output=True,
        text=True,
        check=False,
    )
    assert result.returncode == 0, result.stderr
    assert "success=True" in result.stdout, result.stdout
    gif = Image.open(tmp_path / "episode.gif")
    assert gif.n_frames > 2 and gif.size == (96, 64)
    world_map = np.asarray(Image.open(tmp_path / "trajectory.png").convert("RGB"))
    red_path = (world_map[..., 0] > 200) & (world_map[..., 1] < 100)
    assert red_path.sum() > 50, "the path is drawn"
