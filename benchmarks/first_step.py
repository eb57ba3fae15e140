"""How long a new env takes to its first observation and first steps (no first-step stall for
batch size 1: `docs/ARCHITECTURE.md`, "Threading"; figures in `docs/BENCHMARKS.md`, "Environment
throughput").

For each batch size: build the env, ``reset`` (the first scene is prepared here), then 300 steps of
the 90 %-oracle agent (~50-step episodes, so later resets enter new scenes of the 8); prints the
seconds to the first observation, the first step, and the median and slowest of the other steps
(the slowest is a reset into a new scene). Each run is a fresh process, so no cache is warm.

    python benchmarks/first_step.py                     # batch sizes 1 and 16, default env
    python benchmarks/first_step.py --batch-sizes 1 --repeats 3
"""

from __future__ import annotations

import argparse
import json
import subprocess
import sys

from machine import describe

CHILD = """
import json, sys, time
import numpy as np
import avsim
n = int(sys.argv[1])
t0 = time.perf_counter()
envs = avsim.AudioGoalVectorEnv(n, oracle_actions=True)
_, info = envs.reset(seed=0)
reset_s = time.perf_counter() - t0
rng = np.random.default_rng(0)
steps = []
for _ in range(300):
    oracle = np.asarray(info["oracle_action"])
    action = np.where(rng.random(n) < 0.1, rng.integers(1, 4, n), oracle)
    t = time.perf_counter()
    _, _, _, _, info = envs.step(action)
    steps.append(time.perf_counter() - t)
print(json.dumps({"reset_s": reset_s, "first_step_s": steps[0], "median_s": float(np.median(steps[1:])),
                  "max_s": max(steps[1:])}))
"""


def main() -> None:
    parser = argparse.ArgumentParser(
        description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter
    )
    parser.add_argument("--batch-sizes", default="1,16")
    parser.add_argument("--repeats", type=int, default=3)
    args = parser.parse_args()
    print(describe())
    print("| envs | run | to first observation s | first step ms | next steps median ms | slowest ms |")
    print("|---:|---:|---:|---:|---:|---:|")
    for n in [int(b) for b in args.batch_sizes.split(",")]:
        for r in range(args.repeats):
            out = subprocess.run(
                [sys.executable, "-c", CHILD, str(n)], capture_output=True, text=True, check=True
            )
            m = json.loads(out.stdout.strip().splitlines()[-1])
            print(
                f"| {n} | {r + 1} | {m['reset_s']:.2f} | {1e3 * m['first_step_s']:.1f} | "
                f"{1e3 * m['median_s']:.2f} | {1e3 * m['max_s']:.1f} |"
            )


if __name__ == "__main__":
    main()
