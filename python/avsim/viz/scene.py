"""Top-down map of a scene (floors by room kind, walls, door gaps, furniture, navigation graph)
and, when the renderer is available, depth/RGB views from a few nodes."""

from __future__ import annotations

import argparse
from pathlib import Path

import numpy as np

import avsim
from avsim.viz.floorplan import draw_floor_plan, figure_size


def add_arguments(parser: argparse.ArgumentParser) -> None:
    parser.add_argument("--seed", type=int, default=0, help="procedural scene seed")
    parser.add_argument("--preset", default="replica", choices=["replica", "mp3d"], help="scene family")
    parser.add_argument("--file", default=None, help="load this mesh instead of generating one")
    parser.add_argument(
        "--spacing",
        type=float,
        default=None,
        help="grid spacing in metres (default: the preset's, 0.5 replica, 1.0 mp3d)",
    )
    parser.add_argument("--out", required=True, help="output directory")
    parser.add_argument("--views", type=int, default=3, help="number of rendered poses")


def draw_map(scene: avsim.Scene, graph: avsim.NavGraph | None, path: Path, title: str) -> None:
    """Writes the top-down map of `scene` (and `graph`) to `path` (PNG), with its key beside it."""
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    fig, ax = plt.subplots(figsize=figure_size(scene))
    handles = draw_floor_plan(ax, scene, graph)
    num_nodes = 0 if graph is None else graph.num_nodes
    area = sum((r["max_xz"][0] - r["min_xz"][0]) * (r["max_xz"][1] - r["min_xz"][1]) for r in scene.rooms)
    ax.set_title(f"{title} — {len(scene.rooms)} rooms, {area:.1f} m², {num_nodes} nav nodes")
    ax.legend(handles=handles, loc="upper left", bbox_to_anchor=(1.01, 1.0), fontsize=8)
    fig.tight_layout()
    fig.savefig(path, dpi=110)
    plt.close(fig)


def render_views(scene: avsim.Scene, graph: avsim.NavGraph, out: Path, stem: str, count: int) -> list[Path]:
    """Depth and RGB PNGs from `count` nodes spread over the graph, if `Scene.render` exists."""
    if not hasattr(avsim.Scene, "render"):
        print("note: avsim.Scene.render is not available in this build; skipping depth/RGB views")
        return []
    from PIL import Image

    written = []
    pos = graph.positions
    for k in range(count):
        node = (k * graph.num_nodes) // max(count, 1)
        x, y, z = (float(c) for c in pos[node])
        eye = (x, y + 1.25, z)

        # Face the most open of the four headings, so the view shows a room rather than a wall.
        def openness(yaw: float, eye: tuple[float, float, float] = eye) -> float:
            return float(scene.render(eye, yaw, 32, 32)["depth"].mean())

        yaw = max((90.0 * h for h in range(4)), key=openness)
        obs = scene.render(eye, yaw, 256, 256)
        depth = np.asarray(obs["depth"], dtype=np.float32).squeeze()
        written.append(_depth_figure(depth, out / f"{stem}_view{k}_depth.png", f"view {k}, yaw {yaw:.0f}°"))
        p = out / f"{stem}_view{k}_rgb.png"
        Image.fromarray(np.asarray(obs["rgb"], dtype=np.uint8)).save(p)
        written.append(p)
    return written


def _depth_figure(depth: np.ndarray, path: Path, title: str) -> Path:
    """``depth`` (H, W) metres as a colour map with its scale in metres (near is bright)."""
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    fig, ax = plt.subplots(figsize=(4.0, 3.4), dpi=100)
    image = ax.imshow(depth, cmap="magma_r", vmin=0.0, vmax=max(float(depth.max()), 1e-3))
    ax.set_title(f"depth, {title}", fontsize=9)
    ax.set_axis_off()
    fig.colorbar(image, ax=ax, fraction=0.046, pad=0.04).set_label("distance along the view axis (m)")
    fig.savefig(path, bbox_inches="tight")
    plt.close(fig)
    return path


def run(args: argparse.Namespace) -> int:
    out = Path(args.out)
    out.mkdir(parents=True, exist_ok=True)
    if args.file:
        scene = avsim.Scene.from_file(args.file)
        title = f"{scene.name}"
    else:
        scene = avsim.Scene.procedural(args.seed, args.preset)
        title = f"{args.preset} seed {args.seed}"
    graph = scene.nav_graph(args.spacing) if args.spacing else scene.nav_graph()
    stem = scene.name
    map_path = out / f"{stem}_map.png"
    draw_map(scene, graph, map_path, title)
    print(f"wrote {map_path}")
    for p in render_views(scene, graph, out, stem, args.views):
        print(f"wrote {p}")
    return 0
