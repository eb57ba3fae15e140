"""Rays/s of avsim's BVH against Open3D's RaycastingScene (Embree) on the same mesh and rays.

Mesh: the 12 m x 12 m box apartment fixture (``avsim::testing::box_apartment`` in Rust),
exported through the hidden hook ``_native._testing.box_apartment_arrays`` and loaded into both.
Rays: (a) 1M random rays (origins uniform in the mesh bounds, directions uniform on the sphere);
(b) the camera rays of 128x128 / 90 deg frames at poses spread over the floor (~1M rays).
Both engines single-threaded (Open3D ``nthreads=1``) and with 2 threads; results checked for
agreement (median |diff| of hit distances, share of rays where both agree on hit/miss and distance).

    python benchmarks/raycast_vs_open3d.py [--rays 1000000] [--repeats 3]
"""

from __future__ import annotations

import argparse
import math
import time

import numpy as np
import open3d as o3d

from avsim._native import _testing
from machine import describe


def random_rays(
    rng: np.random.Generator, lo: np.ndarray, hi: np.ndarray, n: int
) -> tuple[np.ndarray, np.ndarray]:
    origins = rng.uniform(lo, hi, size=(n, 3)).astype(np.float32)
    dirs = rng.normal(size=(n, 3))
    dirs /= np.linalg.norm(dirs, axis=1, keepdims=True)
    return origins, dirs.astype(np.float32)


def camera_rays(n_frames: int, size: int = 128, hfov_deg: float = 90.0) -> tuple[np.ndarray, np.ndarray]:
    """Pixel-centre rays of `n_frames` poses at 1.25 m, headings 0/90/180/270 (avsim's convention)."""
    tan_x = math.tan(math.radians(hfov_deg) / 2)
    c = (2 * (np.arange(size) + 0.5) / size - 1) * tan_x
    x, y = np.meshgrid(c, -c)
    cam = np.stack([x, y, -np.ones_like(x)], axis=-1).reshape(-1, 3)
    cam /= np.linalg.norm(cam, axis=1, keepdims=True)
    origins, dirs = [], []
    for i in range(n_frames):
        eye = np.array([0.5 + (i * 7 % 23) * 0.5, 1.25, 0.5 + (i * 5 % 23) * 0.5])
        yaw = math.radians(90.0 * (i % 4))
        cs, sn = math.cos(yaw), math.sin(yaw)
        d = np.stack([cam[:, 0] * cs + cam[:, 2] * sn, cam[:, 1], -cam[:, 0] * sn + cam[:, 2] * cs], axis=1)
        dirs.append(d)
        origins.append(np.broadcast_to(eye, d.shape))
    return np.concatenate(origins).astype(np.float32), np.concatenate(dirs).astype(np.float32)


def best_time(fn, repeats: int) -> tuple[float, float]:
    """Best wall time and best process CPU time (all threads) of `repeats` calls, in seconds.

    CPU time is the fair per-core measure on a busy shared machine, where wall time also counts
    the time other processes hold the cores.
    """
    best_wall, best_cpu = math.inf, math.inf
    for _ in range(repeats):
        w0, c0 = time.perf_counter(), time.process_time()
        fn()
        best_wall = min(best_wall, time.perf_counter() - w0)
        best_cpu = min(best_cpu, time.process_time() - c0)
    return best_wall, best_cpu


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--rays", type=int, default=1_000_000)
    parser.add_argument("--repeats", type=int, default=3)
    args = parser.parse_args()
    print(describe())

    vertices, triangles = _testing.box_apartment_arrays(0, 7)
    scene = _testing.scene_from_arrays(vertices, triangles)
    o3d_scene = o3d.t.geometry.RaycastingScene()
    o3d_scene.add_triangles(o3d.core.Tensor(vertices), o3d.core.Tensor(triangles))
    print(f"mesh: box apartment, {len(triangles)} triangles")
    print(f"open3d {o3d.__version__}")

    rng = np.random.default_rng(0)
    lo, hi = vertices.min(axis=0), vertices.max(axis=0)
    sets = {
        "random": random_rays(rng, lo, hi, args.rays),
        "camera 128x128": camera_rays(max(1, args.rays // (128 * 128))),
    }
    print(
        "| rays | threads | avsim Mrays/s per core (wall) | Open3D Mrays/s per core (wall) "
        "| ratio per core (wall) | agree | median abs diff (m) |"
    )
    print("|---|---|---|---|---|---|---|")
    for name, (origins, dirs) in sets.items():
        o3d_rays = o3d.core.Tensor(np.concatenate([origins, dirs], axis=1))
        for threads in (1, 2):
            ours = _testing.cast_rays(scene, origins, dirs, threads)
            theirs = o3d_scene.cast_rays(o3d_rays, nthreads=threads)["t_hit"].numpy()
            w_ours, c_ours = best_time(
                lambda o=origins, d=dirs, k=threads: _testing.cast_rays(scene, o, d, k), args.repeats
            )
            w_theirs, c_theirs = best_time(
                lambda r=o3d_rays, k=threads: o3d_scene.cast_rays(r, nthreads=k), args.repeats
            )
            both = np.isfinite(ours) & np.isfinite(theirs)
            same_class = np.isfinite(ours) == np.isfinite(theirs)
            diff = np.abs(ours[both] - theirs[both])
            agree = np.mean(same_class & (~both | (np.abs(ours - theirs) < 1e-3)))
            n = len(origins)
            print(
                f"| {name} ({n}) | {threads} | {n / c_ours / 1e6:.2f} ({n / w_ours / 1e6:.2f}) "
                f"| {n / c_theirs / 1e6:.2f} ({n / w_theirs / 1e6:.2f}) "
                f"| {c_theirs / c_ours:.2f}x ({w_theirs / w_ours:.2f}x) | {agree:.5f} "
                f"| {np.median(diff) if diff.size else 0:.2e} |"
            )


if __name__ == "__main__":
    main()
