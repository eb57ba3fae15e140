"""What a change to the simulator does to its observations: dump every observation of a fixed run
with one build, dump again with another, and compare field by field.

The run: 16 envs (2 scenes × 8 sources, 32×32 depth, spectrogram and waveform, oracle actions with
10 % random moves), 200 steps, at 16 kHz and at 44.1 kHz. ``diff`` prints per field whether the two
dumps are bit-identical and otherwise the largest absolute difference, the largest magnitude and
the share of values that differ.

    python benchmarks/observation_diff.py dump before.npz      # with the old build installed
    python benchmarks/observation_diff.py dump after.npz       # with the new one
    python benchmarks/observation_diff.py diff before.npz after.npz
"""

from __future__ import annotations

import argparse

import numpy as np

NUM_ENVS = 16
STEPS = 200
SAMPLE_RATES = (16000, 44100)


def dump(path: str) -> None:
    import avsim

    out: dict[str, np.ndarray] = {}
    for sample_rate in SAMPLE_RATES:
        env = avsim.AudioGoalVectorEnv(
            NUM_ENVS,
            oracle_actions=True,
            num_scenes=2,
            sources_per_scene=8,
            seed=0,
            sensors=["depth", "spectrogram", "waveform"],
            sample_rate=sample_rate,
            width=32,
            height=32,
        )
        obs, info = env.reset(seed=0)
        rng = np.random.default_rng(0)
        steps: dict[str, list[np.ndarray]] = {}
        for _ in range(STEPS):
            explore = rng.random(NUM_ENVS) < 0.1
            actions = np.where(explore, rng.integers(1, 4, NUM_ENVS), info["oracle_action"])
            obs, reward, terminated, truncated, info = env.step(actions)
            done = terminated | truncated
            fields = {**obs, "reward": reward, "done": done, "distance": info["distance_to_goal"]}
            for name, value in fields.items():
                steps.setdefault(f"{name}@{sample_rate}", []).append(np.array(value, copy=True))
        env.close()
        out.update({name: np.stack(values) for name, values in steps.items()})
    np.savez(path, **out)
    print(f"{len(out)} fields × {STEPS} steps written to {path}")


def diff(before_path: str, after_path: str) -> None:
    before, after = np.load(before_path), np.load(after_path)
    for name in sorted(set(before) | set(after)):
        if name not in before or name not in after:
            print(f"{name}: only in {'the second' if name in after else 'the first'} dump")
            continue
        a, b = before[name], after[name]
        if a.shape != b.shape:
            print(f"{name}: shapes differ, {a.shape} vs {b.shape}")
        elif np.array_equal(a, b):
            print(f"{name}: bit-identical")
        else:
            gap = np.abs(a.astype(np.float64) - b.astype(np.float64))
            print(
                f"{name}: max |difference| {gap.max():.3g}, max |value| {np.abs(a).max():.3g}, "
                f"{np.mean(gap > 0):.1%} of values differ"
            )


def main() -> None:
    fmt = argparse.RawDescriptionHelpFormatter
    parser = argparse.ArgumentParser(description=__doc__, formatter_class=fmt)
    commands = parser.add_subparsers(dest="command", required=True)
    commands.add_parser("dump", help="run the fixed episodes, write every observation").add_argument("out")
    compare = commands.add_parser("diff", help="compare two dumps field by field")
    compare.add_argument("before")
    compare.add_argument("after")
    args = parser.parse_args()
    if args.command == "dump":
        dump(args.out)
    else:
        diff(args.before, args.after)


if __name__ == "__main__":
    main()
