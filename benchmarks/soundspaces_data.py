"""avsim on SoundSpaces-layout data, side by side with avsim on the procedural scene and with the
SoundSpaces-path reference env of ``benchmarks/reference_env.py`` (issue: SoundSpaces data).

The scene is ``replica-1000000`` (the first train scene) exported with ``avsim.SoundSpacesExport``
at 44.1 kHz (``--sources`` goals, RIRs from every node and heading as WAV files); then, for
``--seconds`` each, with the same 90 %-oracle agent and ``--num-envs`` envs, depth 128×128 +
44.1 kHz spectrogram:

* ``avsim, procedural``: ``preset="replica"``, our acoustics (traced at the first reset);
* ``avsim, SoundSpaces data``: ``preset="soundspaces-replica", data_root=<export>``: meshes, graph,
  episodes and RIR files read from the layout (RIRs read on demand into the RIR cache);
* ``reference``: Gymnasium ``AsyncVectorEnv`` of Open3D depth + scipy/librosa audio over the same
  RIRs from disk, one process per env (``reference_env.ReferenceAudioGoalEnv``).

    python benchmarks/soundspaces_data.py                    # 16 envs, 10 s each
    python benchmarks/soundspaces_data.py --num-envs 4 --seconds 5
"""

from __future__ import annotations

import argparse
import os
import shutil
import sys
import tempfile
import time
from pathlib import Path

import gymnasium as gym
import numpy as np

sys.path.insert(0, str(Path(__file__).resolve().parent))
from reference_env import ReferenceAudioGoalEnv, time_env

SAMPLE_RATE = 44_100
SCENE_SEED = 1_000_000


def main() -> None:
    parser = argparse.ArgumentParser(
        description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter
    )
    parser.add_argument("--num-envs", type=int, default=16)
    parser.add_argument("--seconds", type=float, default=10.0)
    parser.add_argument("--sources", type=int, default=4, help="goals of the one scene")
    args = parser.parse_args()

    import avsim
    from avsim._native import _testing

    work = Path(tempfile.mkdtemp(prefix="avsim_ss_bench_"))
    t0 = time.perf_counter()
    export = avsim.SoundSpacesExport(
        work / "data", preset="replica", scenes=1, episodes=50, sources=args.sources, splits=["train"]
    )
    (scene,) = [export.export_scene(split, k) for split, k in export.scenes()]
    root = Path(export.finish())
    print(
        f"exported {scene['name']} ({scene['nodes']} nodes, {scene['rirs']:,} RIR files, "
        f"{scene['rir_bytes'] / 2**20:.0f} MiB) in {time.perf_counter() - t0:.1f} s (not timed)"
    )

    common = dict(sample_rate=SAMPLE_RATE, oracle_actions=True)
    rows = []
    ours = avsim.AudioGoalVectorEnv(
        args.num_envs, preset="replica", num_scenes=1, sources_per_scene=args.sources, **common
    )
    rows.append(("avsim, procedural (our acoustics)", *time_env(ours, args.seconds)))
    name = f"replica-{SCENE_SEED}"
    goals = [int(g) for g in _testing.source_nodes(ours._native, name)]
    rir_dir = work / "npy"
    rir_dir.mkdir()
    for g in goals:
        np.save(rir_dir / f"{name}_{g}.npy", _testing.goal_rirs(ours._native, name, g))
    sound_path = str(rir_dir / "telephone.npy")
    np.save(sound_path, avsim.sound_samples("telephone", SAMPLE_RATE))
    ours.close()

    data = avsim.AudioGoalVectorEnv(
        args.num_envs, preset="soundspaces-replica", data_root=str(root), **common
    )
    rows.append(("avsim, SoundSpaces data (RIR WAV files)", *time_env(data, args.seconds)))
    data.close()

    def make(i: int):
        return lambda: ReferenceAudioGoalEnv(
            SCENE_SEED, "replica", str(rir_dir), goals, sound_path, sample_rate=SAMPLE_RATE, seed=i
        )

    t0 = time.perf_counter()
    theirs = gym.vector.AsyncVectorEnv([make(i) for i in range(args.num_envs)], context="spawn")
    start = time.perf_counter() - t0
    ref_sps, ref_warm = time_env(theirs, args.seconds)
    theirs.close()
    rows.append(("reference (AsyncVectorEnv, Open3D + scipy + librosa)", ref_sps, start + ref_warm))

    print(
        f"\n{args.num_envs} envs, depth 128×128 + 44.1 kHz spectrogram, 90 %-oracle agent, "
        f"{args.seconds:.0f} s each"
    )
    print("| env | steps/s | warm-up s | × reference |\n|---|---:|---:|---:|")
    for label, sps, warm in rows:
        print(f"| {label} | {sps:,.0f} | {warm:.1f} | {sps / ref_sps:.1f}× |")
    shutil.rmtree(work, ignore_errors=True)
    print(f"(load average at the end: {os.getloadavg()[0]:.2f})")


if __name__ == "__main__":
    main()
