"""Mesh loading: avsim.Scene.from_file against trimesh and Open3D on the same files.

Writes a Replica-like binary PLY (a 1000 x 1000 vertex height field of quads with per-vertex
colours, z up, ~2 M triangles) and the OBJ avsim exports from it, then times each reader once per
repeat and reports the best. avsim's time includes building the ray-query BVH (Scene.from_file
always does); the peers only parse.

    python benchmarks/bench_mesh_io.py [--size 1000] [--repeats 3]
"""

from __future__ import annotations

import argparse
import tempfile
import time
from pathlib import Path

import numpy as np

import avsim


def write_height_field_ply(path: Path, n: int) -> int:
    xs, ys = np.meshgrid(np.arange(n, dtype=np.float32) * 0.01, np.arange(n, dtype=np.float32) * 0.01)
    fields = [("x", "<f4"), ("y", "<f4"), ("z", "<f4"), ("red", "u1"), ("green", "u1"), ("blue", "u1")]
    vertex = np.zeros(n * n, dtype=fields)
    vertex["x"], vertex["y"], vertex["z"] = xs.ravel(), ys.ravel(), 0.1 * np.sin(xs.ravel() * 7.0)
    vertex["red"], vertex["green"], vertex["blue"] = 200, 180, 150
    corner = (np.arange(n - 1)[:, None] * n + np.arange(n - 1)[None, :]).ravel()
    face = np.zeros(len(corner), dtype=[("n", "u1"), ("a", "<i4"), ("b", "<i4"), ("c", "<i4"), ("d", "<i4")])
    face["n"], face["a"], face["b"], face["c"], face["d"] = 4, corner, corner + 1, corner + n + 1, corner + n
    header = (
        "ply\nformat binary_little_endian 1.0\n"
        f"element vertex {len(vertex)}\nproperty float x\nproperty float y\nproperty float z\n"
        "property uchar red\nproperty uchar green\nproperty uchar blue\n"
        f"element face {len(face)}\nproperty list uchar int vertex_indices\nend_header\n"
    )
    path.write_bytes(header.encode() + vertex.tobytes() + face.tobytes())
    return 2 * len(face)


def best_of(repeats: int, load, path: Path) -> tuple[float, int]:
    best, triangles = float("inf"), 0
    for _ in range(repeats):
        start = time.perf_counter()
        triangles = load(path)
        best = min(best, time.perf_counter() - start)
    return best, triangles


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--size", type=int, default=1000, help="vertices per side of the height field")
    parser.add_argument("--repeats", type=int, default=3)
    args = parser.parse_args()

    readers = {"avsim Scene.from_file (+BVH)": lambda p: avsim.Scene.from_file(p, up_axis="z").num_triangles}
    try:
        import trimesh

        readers["trimesh.load"] = lambda p: len(trimesh.load(p, force="mesh", process=False).faces)
    except ImportError:
        pass
    try:
        import open3d

        readers["open3d read_triangle_mesh"] = lambda p: len(open3d.io.read_triangle_mesh(str(p)).triangles)
    except ImportError:
        pass

    with tempfile.TemporaryDirectory() as tmp:
        ply = Path(tmp) / "field.ply"
        expected = write_height_field_ply(ply, args.size)
        obj = Path(tmp) / "field.obj"
        avsim.Scene.from_file(ply).export(obj)
        for path in (ply, obj):
            size_mb = path.stat().st_size / 1e6
            print(f"{path.suffix} ({size_mb:.0f} MB, {expected} triangles)")
            for name, load in readers.items():
                seconds, triangles = best_of(args.repeats, load, path)
                print(f"  {name:32s} {seconds:7.3f} s  {triangles} triangles")


if __name__ == "__main__":
    main()
