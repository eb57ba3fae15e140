"""``python -m avsim.viz acoustics``: something to listen to and look at.

Writes binaural WAVs of a bank sound heard from a few nodes of a procedural home (near the source,
far away, behind a wall, through a door), a PNG of their impulse responses and energy decay
curves, and a PNG map of the direct-to-reverberant ratio over the navigation grid.
"""

from __future__ import annotations

import argparse
import wave
from pathlib import Path

import numpy as np

import avsim

EAR_HEIGHT_M = 1.25


def add_arguments(parser: argparse.ArgumentParser) -> None:
    """Registers this subcommand's options."""
    parser.add_argument("--seed", type=int, default=0, help="procedural scene seed")
    parser.add_argument("--preset", default="replica", choices=("replica", "mp3d"), help="scene family")
    parser.add_argument("--sound", default="telephone", help="sound-bank name (see avsim.sound_names())")
    parser.add_argument("--seconds", type=float, default=4.0, help="length of each WAV")
    parser.add_argument("--sample-rate", type=int, default=16000, help="Hz: 16000 or 44100")
    parser.add_argument("--out", type=Path, required=True, help="output folder")


def _room_of(point: np.ndarray, rooms: list[dict[str, object]]) -> int:
    for i, room in enumerate(rooms):
        (x0, z0), (x1, z1) = room["min_xz"], room["max_xz"]  # type: ignore[misc]
        if x0 <= point[0] <= x1 and z0 <= point[2] <= z1:
            return i
    return -1


def pick_listeners(
    positions: np.ndarray, geodesic: np.ndarray, source_node: int, rooms: list[dict[str, object]]
) -> dict[str, int]:
    """Nodes that show the acoustics: near the source, far, behind a wall, through a door."""
    source = positions[source_node]
    euclid = np.linalg.norm((positions - source)[:, [0, 2]], axis=1)
    room = np.array([_room_of(p, rooms) for p in positions])
    same = room == room[source_node]
    reachable = np.isfinite(geodesic)
    picks: dict[str, int] = {}
    near = np.where(same & (euclid > 0.9), euclid, np.inf)
    picks["near"] = int(np.argmin(near)) if np.isfinite(near).any() else source_node
    picks["far"] = int(np.argmax(np.where(reachable, geodesic, -1.0)))
    other = (~same) & reachable & (euclid > 0.5)
    ratio = np.where(other, geodesic / np.maximum(euclid, 1e-6), 0.0)
    behind = np.where(other & (ratio > 1.8), euclid, np.inf)
    if np.isfinite(behind).any():
        picks["behind_wall"] = int(np.argmin(behind))
    door = np.where(other & (ratio < 1.15) & (euclid > 2.0), euclid, np.inf)
    if np.isfinite(door).any():
        picks["through_door"] = int(np.argmin(door))
    return picks


def convolve(sound: np.ndarray, rir: np.ndarray, seconds: float, sample_rate: int) -> np.ndarray:
    """(2, N) binaural signal: the looped sound convolved with each ear's impulse response."""
    n = int(seconds * sample_rate)
    looped = np.resize(sound, n)
    size = 1 << int(np.ceil(np.log2(n + rir.shape[1])))
    spectrum = np.fft.rfft(looped, size)
    return np.stack([np.fft.irfft(spectrum * np.fft.rfft(ear, size), size)[:n] for ear in rir])


def write_wav(path: Path, stereo: np.ndarray, sample_rate: int, peak: float) -> None:
    """16-bit stereo WAV, scaled by a shared `peak` so levels compare across files."""
    pcm = np.clip(stereo / peak * 0.9, -1.0, 1.0)
    frames = (pcm.T * 32767).astype("<i2").tobytes()
    with wave.open(str(path), "wb") as f:
        f.setnchannels(2)
        f.setsampwidth(2)
        f.setframerate(sample_rate)
        f.writeframes(frames)


def energy_decay_db(ir: np.ndarray) -> np.ndarray:
    """Schroeder backward-integrated energy decay curve in dB (0 dB at t = 0)."""
    energy = np.cumsum((ir.astype(np.float64) ** 2)[::-1])[::-1]
    return 10 * np.log10(np.maximum(energy / max(energy[0], 1e-30), 1e-12))


def run(args: argparse.Namespace) -> int:
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    out: Path = args.out
    out.mkdir(parents=True, exist_ok=True)
    sr = args.sample_rate
    scene = avsim.Scene.procedural(args.seed, args.preset)
    graph = scene.nav_graph()
    positions = np.asarray(graph.positions)
    ears = positions + np.array([0.0, EAR_HEIGHT_M, 0.0], dtype=np.float32)
    rooms = scene.rooms
    # The source sits in the largest room, at the node closest to its centre.
    biggest = max(rooms, key=lambda r: (r["max_xz"][0] - r["min_xz"][0]) * (r["max_xz"][1] - r["min_xz"][1]))
    (x0, z0), (x1, z1) = biggest["min_xz"], biggest["max_xz"]
    centre = np.array([(x0 + x1) / 2, 0.0, (z0 + z1) / 2])
    source_node = int(np.argmin(np.linalg.norm((positions - centre)[:, [0, 2]], axis=1)))
    source = tuple(float(c) for c in ears[source_node])
    geodesic = np.asarray(graph.geodesic_distances(source_node))
    picks = pick_listeners(positions, geodesic, source_node, rooms)
    sound = np.asarray(avsim.sound_samples(args.sound, sr), dtype=np.float64)

    rirs: dict[str, np.ndarray] = {}
    signals: dict[str, np.ndarray] = {}
    for name, node in picks.items():
        listener = ears[node]
        towards = listener - np.asarray(source)
        # Face along +x-ish so that the source is off to one side: yaw 0 faces −z.
        yaw = float(np.degrees(np.arctan2(-towards[0], -towards[2]))) + 90.0
        rir = np.asarray(avsim.binaural_rir(scene, source, tuple(float(c) for c in listener), yaw, sr))
        rirs[name] = rir
        signals[name] = convolve(sound, rir, args.seconds, sr)
    peak = max(float(np.abs(s).max()) for s in signals.values())
    for name, signal in signals.items():
        write_wav(out / f"{args.sound}_{name}.wav", signal, sr, peak)

    fig, axes = plt.subplots(len(rirs), 2, figsize=(11, 2.4 * len(rirs)), squeeze=False)
    for row, (name, rir) in enumerate(rirs.items()):
        t = np.arange(rir.shape[1]) / sr
        ax = axes[row][0]
        ax.plot(t * 1000, rir[0], lw=0.6, label="left")
        ax.plot(t * 1000, rir[1], lw=0.6, alpha=0.7, label="right")
        d = float(np.linalg.norm(ears[picks[name]] - np.asarray(source)))
        ax.set_title(f"{name}: {d:.1f} m straight, {geodesic[picks[name]]:.1f} m walking", fontsize=9)
        ax.set_xlim(0, min(300, t[-1] * 1000))
        ax.set_xlabel("ms")
        ax.legend(fontsize=7, loc="upper right")
        ax = axes[row][1]
        ax.plot(t, energy_decay_db(rir[0]), label="left")
        ax.plot(t, energy_decay_db(rir[1]), label="right")
        ax.set_ylim(-70, 2)
        ax.set_xlabel("s")
        ax.set_ylabel("energy decay (dB)")
        ax.grid(alpha=0.3)
    fig.suptitle(f"{args.preset} seed {args.seed}: binaural impulse responses and Schroeder decay curves")
    fig.tight_layout()
    fig.savefig(out / "rirs.png", dpi=110)
    plt.close(fig)

    drr = avsim.direct_to_reverberant_ratio(
        scene, source, [tuple(float(c) for c in e) for e in ears], quality="accurate"
    )
    fig, ax = plt.subplots(figsize=(8, 7))
    for room in rooms:
        (x0, z0), (x1, z1) = room["min_xz"], room["max_xz"]
        ax.add_patch(plt.Rectangle((x0, z0), x1 - x0, z1 - z0, fill=False, lw=1.5, ec="0.3"))
        label = str(room["kind"]).replace("_", " ")
        ax.text((x0 + x1) / 2, (z0 + z1) / 2, label, ha="center", fontsize=7, color="0.4")
    points = ax.scatter(positions[:, 0], positions[:, 2], c=np.clip(drr, -30, 30), cmap="magma", s=28)
    ax.plot(*positions[source_node, [0, 2]], marker="*", ms=18, color="cyan", mec="k", label="source")
    for name, node in picks.items():
        ax.annotate(name, positions[node, [0, 2]], fontsize=8, color="tab:blue")
    fig.colorbar(points, ax=ax, label="direct-to-reverberant ratio at 1 kHz (dB)")
    ax.set_aspect("equal")
    ax.invert_yaxis()
    ax.set_xlabel("x (m)")
    ax.set_ylabel("z (m)")
    ax.legend(loc="lower right")
    ax.set_title(f"{args.preset} seed {args.seed}: direct-to-reverberant ratio over the grid")
    fig.tight_layout()
    fig.savefig(out / "drr_map.png", dpi=110)
    plt.close(fig)
    for path in sorted(out.iterdir()):
        print(f"wrote {path}")
    return 0
