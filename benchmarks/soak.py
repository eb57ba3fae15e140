"""Soak: a million env steps of a random agent, watching the process for leaks.

16 envs (``--envs``) step ``--steps`` env steps in total (batch steps × envs) in SAME_STEP mode
with random actions, so episodes end all the time (a random STOP ends one) and restart with new
goals, sources and sounds; every ``--reset-every`` batch steps the whole batch is also reset with a
new seed. The caches are kept small, so that they fill during the warm-up and evict (and goals are
traced again) from then on: what the soak watches is what stays after that.

Every ``--sample-every`` batch steps it records the resident memory (VmRSS), the open file
descriptors and the threads of the process. It passes when, after the warm-up (the first
``--warmup`` share of the steps), RSS stays within ``--tolerance`` (5 %) of its value at the end
of the warm-up and the fd and thread counts do not grow.

    python benchmarks/soak.py [--steps 1000000] [--json runs/soak.json]
"""

from __future__ import annotations

import argparse
import json
import os
import sys
import time
from pathlib import Path

import numpy as np

import avsim

CONFIG = {
    "width": 32,
    "height": 32,
    "num_scenes": 4,
    "sources_per_scene": 8,
    "sounds": "multiple",
    "max_steps": 200,
    # Small caches: full after the warm-up, evicting afterwards.
    "frame_cache_mb": 16,
    "rir_cache_mb": 16,
    "field_cache_entries": 8,
}


def _status(field: str) -> int:
    """A number of /proc/self/status (``VmRSS`` in kB, ``Threads``)."""
    for line in Path("/proc/self/status").read_text().splitlines():
        if line.startswith(field + ":"):
            return int(line.split()[1])
    raise KeyError(field)


def sample(env_steps: int, started: float) -> dict[str, float]:
    return {
        "env_steps": env_steps,
        "seconds": round(time.perf_counter() - started, 1),
        "rss_mb": round(_status("VmRSS") / 1024, 1),
        "fds": len(os.listdir("/proc/self/fd")),
        "threads": _status("Threads"),
    }


def main() -> int:
    ap = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    ap.add_argument("--steps", type=int, default=1_000_000, help="env steps in total (batch steps × envs)")
    ap.add_argument("--envs", type=int, default=16)
    ap.add_argument("--reset-every", type=int, default=5000, help="batch steps between full resets")
    ap.add_argument("--sample-every", type=int, default=1000, help="batch steps between measurements")
    ap.add_argument("--warmup", type=float, default=0.2, help="share of the steps before the baseline")
    ap.add_argument("--tolerance", type=float, default=0.05, help="allowed RSS change after the warm-up")
    ap.add_argument("--json", help="also write the samples and the verdict here")
    args = ap.parse_args()

    env = avsim.AudioGoalVectorEnv(args.envs, autoreset_mode="same_step", seed=1, **CONFIG)
    rng = np.random.default_rng(0)
    batch_steps = args.steps // args.envs
    started = time.perf_counter()
    env.reset(seed=0)
    samples = [sample(0, started)]
    episodes = 0
    for t in range(1, batch_steps + 1):
        *_, infos = env.step(rng.integers(0, 4, size=args.envs))
        if "final_info" in infos:
            episodes += int(infos["final_info"]["_episode"].sum())
        if t % args.reset_every == 0:
            env.reset(seed=t)
        if t % args.sample_every == 0 or t == batch_steps:
            samples.append(sample(t * args.envs, started))
            print(json.dumps(samples[-1]), flush=True)
    env.close()

    wall = time.perf_counter() - started
    warm = next(s for s in samples if s["env_steps"] >= args.warmup * batch_steps * args.envs)
    after = [s for s in samples if s["env_steps"] >= warm["env_steps"]]
    rss = [s["rss_mb"] for s in after]
    verdict = {
        "env_steps": batch_steps * args.envs,
        "envs": args.envs,
        "episodes": episodes,
        "seconds": round(wall, 1),
        "env_steps_per_s": round(batch_steps * args.envs / wall),
        "rss_mb_start": samples[0]["rss_mb"],
        "rss_mb_after_warmup": warm["rss_mb"],
        "rss_mb_min_after": min(rss),
        "rss_mb_max_after": max(rss),
        "rss_mb_end": samples[-1]["rss_mb"],
        "rss_change_after_warmup": round(max(rss) / warm["rss_mb"] - 1, 4),
        "fds_after_warmup": warm["fds"],
        "fds_max_after": max(s["fds"] for s in after),
        "threads_after_warmup": warm["threads"],
        "threads_max_after": max(s["threads"] for s in after),
    }
    ok = (
        max(rss) <= warm["rss_mb"] * (1 + args.tolerance)
        and verdict["fds_max_after"] <= warm["fds"]
        and verdict["threads_max_after"] <= warm["threads"]
    )
    verdict["pass"] = ok
    print(json.dumps(verdict, indent=2))
    if args.json:
        Path(args.json).write_text(json.dumps({"config": CONFIG, "verdict": verdict, "samples": samples}, indent=1))
    return 0 if ok else 1


if __name__ == "__main__":
    sys.exit(main())
