"""Frames for ``env.render()`` (and ``python -m avsim.viz episode``): the first-person view beside a
top-down map with the path so far."""

from __future__ import annotations

from typing import Any

import numpy as np
from PIL import Image, ImageDraw

#: Direction of each heading on the map, (dx, dz) in world axes: 0 faces −z, 1 −x, 2 +z, 3 +x.
HEADING_DIRECTIONS = ((0.0, -1.0), (-1.0, 0.0), (0.0, 1.0), (1.0, 0.0))


def top_down_map(
    positions: np.ndarray, trajectory: list[tuple[int, int]], goal: int, size: int = 256
) -> np.ndarray:
    """A (size, size, 3) uint8 map: navigable nodes grey, the path red, start green, goal blue,
    the agent as a yellow arrow. World x runs right, world z runs down."""
    image = Image.new("RGB", (size, size), (24, 24, 28))
    draw = ImageDraw.Draw(image)
    if len(positions) == 0:
        return np.asarray(image)
    xz = positions[:, [0, 2]]
    low, high = xz.min(axis=0), xz.max(axis=0)
    margin = max(12, size // 16)
    scale = (size - 2 * margin) / max(float((high - low).max()), 1e-6)

    def pixel(node: int) -> tuple[float, float]:
        x, z = (xz[node] - low) * scale + margin
        return float(x), float(z)

    radius = float(np.clip(scale * 0.08, 1.0, margin / 3))
    for node in range(len(positions)):
        x, z = pixel(node)
        draw.ellipse((x - radius, z - radius, x + radius, z + radius), fill=(90, 90, 100))
    path = [pixel(node) for node, _ in trajectory]
    if len(path) > 1:
        draw.line(path, fill=(230, 60, 50), width=max(1, int(radius)))
    gx, gz = pixel(goal)
    draw.rectangle((gx - 2 * radius, gz - 2 * radius, gx + 2 * radius, gz + 2 * radius), fill=(60, 120, 255))
    if trajectory:
        sx, sz = path[0]
        draw.ellipse((sx - 2 * radius, sz - 2 * radius, sx + 2 * radius, sz + 2 * radius), fill=(60, 200, 90))
        node, heading = trajectory[-1]
        ax, az = pixel(node)
        dx, dz = HEADING_DIRECTIONS[heading % 4]
        tip = (ax + dx * 4 * radius, az + dz * 4 * radius)
        left = (ax - dz * 1.8 * radius, az + dx * 1.8 * radius)
        right = (ax + dz * 1.8 * radius, az - dx * 1.8 * radius)
        draw.polygon([tip, left, right], fill=(250, 210, 40))
    return np.asarray(image)


def env_frame(native: Any, i: int, size: int = 256) -> np.ndarray:
    """The render() frame of env ``i`` of a native ``BatchEnv``: (size, 2·size, 3) uint8."""
    rgb = native.render_rgb(i, size, size)
    positions, trajectory, goal = native.map_data(i)
    world_map = top_down_map(np.asarray(positions, dtype=np.float32), trajectory, goal, size)
    return np.concatenate([rgb, world_map], axis=1)
