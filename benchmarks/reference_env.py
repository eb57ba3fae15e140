"""avsim against an AudioGoal env built from peers, side by side in one script (`docs/BENCHMARKS.md`,
"Environment throughput").

The reference is what a user would otherwise write: a ``gymnasium.Env`` per process under
Gymnasium's ``AsyncVectorEnv``, with

* depth from Open3D's Embree ``RaycastingScene`` over the same scene mesh (``scene.triangles()``),
  pinhole 128×128, 90° HFOV, z-depth clipped to 10 m and scaled to [0, 1] as avsim does;
* the same navigation graph (``scene.nav_graph()``: ``neighbor``, ``geodesic_distances``);
* audio the SoundSpaces way: binaural RIRs precomputed and stored on disk per (scene, source) —
  here the very RIRs avsim's envs hear, written as ``.npy`` files (``_native._testing.goal_rirs``, the
  analogue of SoundSpaces' downloaded RIR wavs) and read per step from the memory-mapped file;
  ``scipy.signal.fftconvolve`` of the looped sound's previous + current second with each ear's RIR,
  keeping the last second; ``librosa.stft`` (n_fft 512, hop 160, win 400) magnitude,
  ``skimage.measure.block_reduce((4, 4), np.mean)``, ``log1p``, channels last.

Both run the same agent (the oracle's action 90 % of the time, else a random move: ~50-step episodes,
so resets with new sources are frequent) on the same scene and source pool, for ``--seconds`` each.
RIR precomputation is not timed (SoundSpaces users download it); avsim's scene precompute (first
reset) is reported separately as its warm-up.

    python benchmarks/reference_env.py                 # 16 envs each, 10 s each, 16 kHz
    python benchmarks/reference_env.py --sample-rate 44100
    python benchmarks/reference_env.py --num-envs 4 --seconds 5
"""

from __future__ import annotations

import argparse
import os
import shutil
import tempfile
import time

import gymnasium as gym
import numpy as np

from machine import describe

EAR_HEIGHT_M = 1.25
MAX_DEPTH_M = 10.0


class ReferenceAudioGoalEnv(gym.Env):
    """AudioGoal over Open3D depth + scipy/librosa/skimage audio, RIRs read from disk."""

    def __init__(
        self,
        scene_seed: int,
        preset: str,
        rir_dir: str,
        goals: list[int],
        sound_path: str,
        sample_rate: int = 16000,
        size: int = 128,
        max_steps: int = 500,
        seed: int = 0,
    ) -> None:
        import open3d as o3d

        import avsim

        scene = avsim.Scene.procedural(scene_seed, preset)
        self.name = f"{preset}-{scene_seed}"
        self.nav = scene.nav_graph()
        self.positions = np.asarray(self.nav.positions, dtype=np.float32)
        vertices, faces, _ = scene.triangles()
        self.raycaster = o3d.t.geometry.RaycastingScene()
        self.raycaster.add_triangles(
            o3d.core.Tensor(np.ascontiguousarray(vertices, dtype=np.float32)),
            o3d.core.Tensor(np.ascontiguousarray(faces, dtype=np.uint32)),
        )
        # Camera-space pixel directions (x right, y up, −z forward), z-component −1.
        f = (size / 2) / np.tan(np.radians(90.0) / 2)
        u = (np.arange(size) + 0.5 - size / 2) / f
        xs, ys = np.meshgrid(u, -u)
        self.cam_dirs = np.stack([xs, ys, -np.ones_like(xs)], -1).reshape(-1, 3).astype(np.float32)
        self.size = size
        self.sr = sample_rate
        self.sound = np.load(sound_path)
        self.rir_dir = rir_dir
        self.goals = goals
        self.distances = {g: np.asarray(self.nav.geodesic_distances(g)) for g in goals}
        self.rirs = {}
        self.max_steps = max_steps
        self.rng = np.random.default_rng(seed)
        frames = 1 + sample_rate // 160  # librosa's centred STFT
        self.observation_space = gym.spaces.Dict(
            {
                "depth": gym.spaces.Box(0.0, 1.0, (size, size, 1), np.float32),
                "spectrogram": gym.spaces.Box(0.0, np.inf, (65, -(-frames // 4), 2), np.float32),
            }
        )
        self.action_space = gym.spaces.Discrete(4)

    # --------------------------------------------------------------- sensors

    def _depth(self) -> np.ndarray:
        import open3d as o3d

        yaw = np.radians(90.0 * self.heading)
        c, s = np.cos(yaw), np.sin(yaw)
        # Rotation about +y by yaw: heading 0 faces −z, heading 1 faces −x.
        rot = np.array([[c, 0, s], [0, 1, 0], [-s, 0, c]], dtype=np.float32)
        dirs = self.cam_dirs @ rot.T
        eye = self.positions[self.node] + np.array([0, EAR_HEIGHT_M, 0], np.float32)
        rays = np.concatenate([np.broadcast_to(eye, dirs.shape), dirs], 1)
        t_hit = self.raycaster.cast_rays(o3d.core.Tensor(rays))["t_hit"].numpy()
        # t is along the un-normalised direction whose forward component is 1: t is z-depth.
        depth = np.clip(np.nan_to_num(t_hit, posinf=MAX_DEPTH_M), 0, MAX_DEPTH_M) / MAX_DEPTH_M
        return depth.reshape(self.size, self.size, 1).astype(np.float32)

    def _rir(self) -> np.ndarray:
        if self.goal not in self.rirs:
            path = os.path.join(self.rir_dir, f"{self.name}_{self.goal}.npy")
            self.rirs[self.goal] = np.load(path, mmap_mode="r")
        return np.asarray(self.rirs[self.goal][self.node, self.heading])

    def _spectrogram(self) -> np.ndarray:
        import librosa
        from scipy.signal import fftconvolve
        from skimage.measure import block_reduce

        sr, x = self.sr, self.sound
        # Previous and current second of the looped sound (silence before time 0).
        t = np.arange((self.steps - 1) * sr, (self.steps + 1) * sr)
        segment = np.where(t >= 0, x[t % len(x)], 0.0).astype(np.float32)
        channels = []
        for h in self._rir():
            y = fftconvolve(segment, h)[sr : 2 * sr]
            mag = np.abs(librosa.stft(y, n_fft=512, hop_length=160, win_length=400))
            channels.append(np.log1p(block_reduce(mag, (4, 4), np.mean)))
        return np.stack(channels, -1).astype(np.float32)

    def _obs(self) -> dict:
        return {"depth": self._depth(), "spectrogram": self._spectrogram()}

    def _oracle(self) -> int:
        d = self.distances[self.goal]
        if self.node == self.goal:
            return 0
        best = lambda h: d[n] if (n := self.nav.neighbor(self.node, h)) is not None else np.inf  # noqa: E731
        if best(self.heading) < d[self.node]:
            return 1
        return 2 if best((self.heading + 1) % 4) < d[self.node] else 3

    def _info(self) -> dict:
        distance = float(self.distances[self.goal][self.node])
        return {"oracle_action": self._oracle(), "distance_to_goal": distance}

    # --------------------------------------------------------------- gymnasium

    def reset(self, *, seed=None, options=None):
        if seed is not None:
            self.rng = np.random.default_rng(seed)
        self.goal = int(self.rng.choice(self.goals))
        d = self.distances[self.goal]
        self.node = int(self.rng.choice(np.flatnonzero(np.isfinite(d) & (d > 0))))
        self.heading = int(self.rng.integers(4))
        self.steps = 0
        return self._obs(), self._info()

    def step(self, action):
        d = self.distances[self.goal]
        before = d[self.node]
        if action == 1:
            n = self.nav.neighbor(self.node, self.heading)
            self.node = self.node if n is None else n
        elif action == 2:
            self.heading = (self.heading + 1) % 4
        elif action == 3:
            self.heading = (self.heading + 3) % 4
        self.steps += 1
        terminated = action == 0
        reward = -0.01 + before - d[self.node] + (10.0 if terminated and self.node == self.goal else 0.0)
        truncated = not terminated and self.steps >= self.max_steps
        return self._obs(), float(reward), terminated, truncated, self._info()


def agent(rng: np.random.Generator, oracle: np.ndarray) -> np.ndarray:
    n = len(oracle)
    return np.where(rng.random(n) < 0.1, rng.integers(1, 4, n), oracle)


def time_env(env, seconds: float) -> tuple[float, float]:
    t0 = time.perf_counter()
    _, info = env.reset(seed=0)
    warmup = time.perf_counter() - t0
    rng = np.random.default_rng(0)
    steps = 0
    t1 = time.perf_counter()
    while time.perf_counter() - t1 < seconds:
        _, _, _, _, info = env.step(agent(rng, np.asarray(info["oracle_action"])))
        steps += env.num_envs
    return steps / (time.perf_counter() - t1), warmup


def main() -> None:
    fmt = argparse.RawDescriptionHelpFormatter
    parser = argparse.ArgumentParser(description=__doc__, formatter_class=fmt)
    parser.add_argument("--num-envs", type=int, default=16)
    parser.add_argument("--seconds", type=float, default=10.0)
    parser.add_argument("--sources", type=int, default=4, help="source pool of the one scene")
    parser.add_argument("--sample-rate", type=int, default=16000, choices=[16000, 44100])
    args = parser.parse_args()
    print(describe())
    sr = args.sample_rate

    import avsim
    from avsim._native import _testing

    preset, seed = "replica", 1_000_000  # the first train scene, "replica-1000000"
    config = dict(
        num_scenes=1, sources_per_scene=args.sources, oracle_actions=True, preset=preset, sample_rate=sr
    )
    ours = avsim.AudioGoalVectorEnv(args.num_envs, **config)
    name = f"{preset}-{seed}"
    goals = [int(g) for g in _testing.source_nodes(ours._native, name)]
    rir_dir = tempfile.mkdtemp(prefix="avsim_ref_rirs_")
    t0 = time.perf_counter()
    for g in goals:
        np.save(os.path.join(rir_dir, f"{name}_{g}.npy"), _testing.goal_rirs(ours._native, name, g))
    sound_path = os.path.join(rir_dir, "telephone.npy")
    np.save(sound_path, avsim.sound_samples("telephone", sr))
    took = time.perf_counter() - t0
    print(f"precomputed RIRs of {len(goals)} sources in {took:.1f} s (not timed) in {rir_dir}")

    avsim_sps, avsim_warm = time_env(ours, args.seconds)
    ours.close()

    def make(i: int):
        return lambda: ReferenceAudioGoalEnv(seed, preset, rir_dir, goals, sound_path, sample_rate=sr, seed=i)

    t0 = time.perf_counter()
    # "spawn": forked workers would inherit the parent's rayon pool without its threads and hang.
    theirs = gym.vector.AsyncVectorEnv([make(i) for i in range(args.num_envs)], context="spawn")
    start = time.perf_counter() - t0
    ref_sps, ref_warm = time_env(theirs, args.seconds)
    theirs.close()

    what = f"depth 128×128 + {sr / 1000:g} kHz spectrogram, 90 %-oracle agent"
    print(f"\n{args.num_envs} envs, {what}, {args.seconds:.0f} s each")
    print("| env | steps/s | warm-up s |\n|---|---:|---:|")
    print(f"| avsim.AudioGoalVectorEnv | {avsim_sps:,.0f} | {avsim_warm:.1f} (first reset: precompute) |")
    print(
        f"| reference (AsyncVectorEnv, Open3D + scipy + librosa) | {ref_sps:,.0f} | "
        f"{start + ref_warm:.1f} (worker start + reset) |"
    )
    print(f"| ratio | {avsim_sps / ref_sps:.1f}× | |")
    shutil.rmtree(rir_dir, ignore_errors=True)  # ~600 MB of .npy RIRs


if __name__ == "__main__":
    main()
