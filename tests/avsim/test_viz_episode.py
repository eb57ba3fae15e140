"""``python -m avsim.viz episode`` writes a trajectory map and an animated GIF."""

from __future__ import annotations

from pathlib import Path

import numpy as np
import pytest
from PIL import Image

import avsim
from viz_cli import run_viz


def test_viz_episode_writes_trajectory_and_gif(tmp_path: Path) -> None:
    result = run_viz("episode", "--agent", "oracle", "--size", "64", "--out", str(tmp_path))
    assert "success=True" in result.stdout, result.stdout
    gif = Image.open(tmp_path / "episode.gif")
    assert gif.n_frames > 2 and gif.size == (96, 64)
    world_map = np.asarray(Image.open(tmp_path / "trajectory.png").convert("RGB"))
    red_path = (world_map[..., 0] > 200) & (world_map[..., 1] < 100)
    assert red_path.sum() > 50, "the path is drawn"


@pytest.mark.parametrize(("seed", "preset"), [(3, "replica"), (1, "mp3d")])
def test_the_floor_plan_key_names_every_colour_it_draws(seed: int, preset: str) -> None:
    import matplotlib

    matplotlib.use("Agg")
    from matplotlib import pyplot as plt
    from matplotlib.collections import PolyCollection
    from matplotlib.colors import to_hex

    from avsim.viz.floorplan import draw_floor_plan

    scene = avsim.Scene.procedural(seed, preset)
    fig, ax = plt.subplots()
    handles = draw_floor_plan(ax, scene, scene.nav_graph())
    keyed = {to_hex(h.get_facecolor()) for h in handles}
    drawn = {to_hex(p.get_facecolor()) for p in ax.patches}  # room floors
    drawn |= {to_hex(c) for c in ax.collections if isinstance(c, PolyCollection) for c in c.get_facecolors()}
    plt.close(fig)
    assert len(drawn) >= 5, "rooms, walls and furniture"
    assert drawn <= keyed, f"colours on the map without a key entry: {sorted(drawn - keyed)}"
