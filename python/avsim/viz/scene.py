"""Top-down map of a scene (floors by room kind, walls, door gaps, furniture, navigation graph)
and, when the renderer is available, depth/RGB views from a few nodes."""

from __future__ import annotations

import argparse
from pathlib import Path

import numpy as np

import avsim

ROOM_COLORS: dict[str, str] = {
    "living_room": "#f3d9a4",
    "bedroom": "#c9d7f2",
    "kitchen": "#d4ecc4",
    "bathroom": "#bfe6ea",
    "hallway": "#e8e0d4",
    "office": "#e6cbe6",
    "dining_room": "#f5c6b8",
    "empty": "#e0e0e0",
}

MATERIAL_COLORS: dict[str, str] = {
    "upholstery": "#4a68a8",
    "wood_furniture": "#8a5a33",
    "tile": "#9fb8bf",
    "concrete": "#8c8c8c",
    "curtain": "#a8323e",
    "glass": "#9fd0e0",
}

WALL_COLOR = "#2b2b2b"
DOOR_COLOR = "#ffffff"


def add_arguments(parser: argparse.ArgumentParser) -> None:
    parser.add_argument("--seed", type=int, default=0, help="procedural scene seed")
    parser.add_argument("--preset", default="replica", choices=["replica", "mp3d"], help="scene family")
    parser.add_argument("--file", default=None, help="load this mesh instead of generating one")
    parser.add_argument("--spacing", type=float, default=None, help="grid spacing in metres")
    parser.add_argument("--out", required=True, help="output directory")
    parser.add_argument("--views", type=int, default=3, help="number of rendered poses")


def _horizontal_faces(vertices: np.ndarray, faces: np.ndarray) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """Triangle xz polygons, their height and the y component of their unit normal."""
    tri = vertices[faces]  # (F, 3, 3)
    normal = np.cross(tri[:, 1] - tri[:, 0], tri[:, 2] - tri[:, 0])
    length = np.linalg.norm(normal, axis=1)
    ny = np.divide(normal[:, 1], length, out=np.zeros_like(length), where=length > 0)
    return tri[:, :, [0, 2]], tri[:, :, 1].mean(axis=1), ny


def draw_map(scene: avsim.Scene, graph: avsim.NavGraph | None, path: Path, title: str) -> None:
    """Writes the top-down map of `scene` (and `graph`) to `path` (PNG)."""
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt
    from matplotlib.collections import LineCollection, PolyCollection
    from matplotlib.patches import Patch, Rectangle

    vertices, faces, materials = scene.triangles()
    names = scene.material_names
    polys, height, ny = _horizontal_faces(vertices, faces)
    top = scene.bounds[1][1]
    lo_x, lo_z = scene.bounds[0][0], scene.bounds[0][2]
    hi_x, hi_z = scene.bounds[1][0], scene.bounds[1][2]
    ceiling = min((r["floor_y"] + r["ceiling_height"] for r in scene.rooms), default=top)

    fig, ax = plt.subplots(figsize=(10, 10 * max(hi_z - lo_z, 1.0) / max(hi_x - lo_x, 1.0) + 1.0))
    kinds = []
    for room in scene.rooms:
        (x0, z0), (x1, z1) = room["min_xz"], room["max_xz"]
        color = ROOM_COLORS.get(room["kind"], "#dddddd")
        ax.add_patch(Rectangle((x0, z0), x1 - x0, z1 - z0, facecolor=color, edgecolor="none", zorder=0))
        ax.text(
            (x0 + x1) / 2,
            (z0 + z1) / 2,
            room["kind"].replace("_", " "),
            ha="center",
            va="center",
            fontsize=8,
            color="#555555",
            zorder=5,
        )
        kinds.append(room["kind"])

    up = ny > 0.9
    down = ny < -0.9
    # Wall tops: up-facing just under the ceiling; door lintels: down-facing undersides in the walls.
    wall_top = up & (height > ceiling - 0.05) & (height < ceiling + 0.05)
    lintel = down & (height > 1.8) & (height < ceiling - 0.1)
    furniture = up & (height > 0.01) & (height < ceiling - 0.05)
    order = np.argsort(height[furniture], kind="stable")
    fidx = np.flatnonzero(furniture)[order]
    colors = [MATERIAL_COLORS.get(names[m], "#777777") for m in materials[fidx]]
    layers = ((fidx, colors, 2.0), (wall_top, WALL_COLOR, 3.0), (lintel, DOOR_COLOR, 3.5))
    for sel, color, z in layers:
        collection = PolyCollection(polys[sel], facecolors=color, edgecolors=color, linewidths=0.3, zorder=z)
        ax.add_collection(collection)

    num_nodes = 0
    if graph is not None:
        pos = graph.positions
        num_nodes = graph.num_nodes
        segs = pos[graph.edges][:, :, [0, 2]]
        ax.add_collection(LineCollection(segs, colors="#2e8b57", linewidths=0.6, alpha=0.7, zorder=4))
        ax.scatter(pos[:, 0], pos[:, 2], s=4, c="#1b5e20", zorder=4.5)

    area = sum((r["max_xz"][0] - r["min_xz"][0]) * (r["max_xz"][1] - r["min_xz"][1]) for r in scene.rooms)
    ax.set_title(f"{title} — {len(scene.rooms)} rooms, {area:.1f} m², {num_nodes} nav nodes")
    handles = [
        Patch(facecolor=ROOM_COLORS.get(k, "#dddddd"), label=k.replace("_", " "))
        for k in dict.fromkeys(kinds)
    ]
    handles += [
        Patch(facecolor=WALL_COLOR, label="wall"),
        Patch(facecolor="#8a5a33", label="furniture"),
        Patch(facecolor="#2e8b57", label="nav graph"),
    ]
    ax.legend(handles=handles, loc="upper left", bbox_to_anchor=(1.01, 1.0), fontsize=8)
    ax.set_xlim(lo_x - 0.3, hi_x + 0.3)
    ax.set_ylim(hi_z + 0.3, lo_z - 0.3)  # z grows downwards: looking down the −y axis with x right
    ax.set_aspect("equal")
    ax.set_xlabel("x (m)")
    ax.set_ylabel("z (m)")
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
