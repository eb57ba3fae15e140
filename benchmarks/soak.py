"""Soak: a million env steps of a random agent, watching the process for leaks.

16 envs (``--envs``) step ``--steps`` env steps in total (batch steps × envs) in SAME_STEP mode
with uniformly random actions, so episodes end all the time (a random STOP ends one after ~4
steps) and restart with new starts, goals (sources) and sounds; every ``--reset-every`` batch steps
the whole batch is also reset with a new seed. The frame, RIR-spectrum and source-segment
spectrum caches are kept small (16 MiB each), so that they fill during the warm-up and evict from
then on; the acoustic field cache holds every source of the pool (4 scenes × 8 sources), because
re-tracing a field costs 0.1–0.2 s and would make a million steps take hours. What the soak
watches is what stays after the warm-up.

Every ``--sample-every`` batch steps it records the resident memory (VmRSS), the open file
descriptors and the threads of the process. It passes when, after the warm-up (the first
``--warmup`` share of the steps), RSS stays within ``--tolerance`` (5 %) of its value at the end
of the warm-up and the fd and thread counts never exceed theirs; otherwise it names the failed
criteria and exits with status 1.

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
    "source_cache_mb": 16,
    # Every source of the pool (num_scenes × sources_per_scene): fields are traced once.
    "field_cache_entries": 32,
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


def criteria(samples: list[dict[str, float]], warmup: float, tolerance: float) -> tuple[dict, list[str]]:
    """The verdict's numbers from the samples, and the criteria that failed (empty: pass)."""
    total = samples[-1]["env_steps"]
    warm = next(s for s in samples if s["env_steps"] >= warmup * total)
    after = [s for s in samples if s["env_steps"] >= warm["env_steps"]]
    rss = [s["rss_mb"] for s in after]
    numbers = {
        "rss_mb_start": samples[0]["rss_mb"],
        "warmup_env_steps": warm["env_steps"],
        "rss_mb_after_warmup": warm["rss_mb"],
        "rss_mb_min_after": min(rss),
        "rss_mb_max_after": max(rss),
        "rss_mb_end": samples[-1]["rss_mb"],
        "rss_change_after_warmup": round(max(rss) / warm["rss_mb"] - 1, 4),
        "rss_change_at_end": round(samples[-1]["rss_mb"] / warm["rss_mb"] - 1, 4),
        "fds_start": samples[0]["fds"],
        "fds_after_warmup": warm["fds"],
        "fds_max_after": max(s["fds"] for s in after),
        "fds_end": samples[-1]["fds"],
        "threads_start": samples[0]["threads"],
        "threads_after_warmup": warm["threads"],
        "threads_max_after": max(s["threads"] for s in after),
        "threads_end": samples[-1]["threads"],
    }
    failed = []
    if max(rss) > warm["rss_mb"] * (1 + tolerance) or min(rss) < warm["rss_mb"] * (1 - tolerance):
        failed.append(
            f"RSS left {warm['rss_mb']} MB ± {tolerance:.0%} after the warm-up: {min(rss)}–{max(rss)} MB"
        )
    if numbers["fds_max_after"] > warm["fds"]:
        failed.append(f"open fds grew from {warm['fds']} to {numbers['fds_max_after']}")
    if numbers["threads_max_after"] > warm["threads"]:
        failed.append(f"threads grew from {warm['threads']} to {numbers['threads_max_after']}")
    return numbers, failed


def main() -> int:
    ap = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    ap.add_argument("--steps", type=int, default=1_000_000, help="env steps in total (batch steps × envs)")
    ap.add_argument("--envs", type=int, default=16)
    ap.add_argument("--reset-every", type=int, default=5000, help="batch steps between full resets")
    ap.add_argument("--sample-every", type=int, default=1000, help="batch steps between measurements")
    ap.add_argument("--warmup", type=float, default=0.2, help="share of the steps before the baseline")
    ap.add_argument("--tolerance", type=float, default=0.05, help="allowed RSS change after the warm-up")
    ap.add_argument("--json", help="also write the config, samples and verdict here")
    args = ap.parse_args()
    if args.envs < 1 or args.steps < args.envs or args.reset_every < 1 or args.sample_every < 1:
        ap.error("need --envs ≥ 1, --steps ≥ --envs, --reset-every ≥ 1 and --sample-every ≥ 1")
    if not 0.0 <= args.warmup < 1.0 or not 0.0 < args.tolerance < 1.0:
        ap.error("need 0 ≤ --warmup < 1 and 0 < --tolerance < 1")

    env = avsim.AudioGoalVectorEnv(args.envs, autoreset_mode="same_step", seed=1, **CONFIG)
    rng = np.random.default_rng(0)
    batch_steps = args.steps // args.envs
    started = time.perf_counter()
    env.reset(seed=0)
    samples = [sample(0, started)]
    episodes = full_resets = 0
    # (scene, goal node, sound) of the episodes autoreset started: shows that new sources came in.
    goals: set[tuple[str, int, str]] = set()
    for t in range(1, batch_steps + 1):
        *_, infos = env.step(rng.integers(0, 4, size=args.envs))
        if "final_info" in infos:
            done = infos["final_info"]["_episode"]
            episodes += int(done.sum())
            current = env.episodes()
            goals.update(
                (current[i]["scene"], current[i]["goal_node"], current[i]["sound"])
                for i in np.flatnonzero(done)
            )
        if t % args.reset_every == 0:
            env.reset(seed=t)
            full_resets += 1
        if t % args.sample_every == 0 or t == batch_steps:
            samples.append(sample(t * args.envs, started))
            print(json.dumps(samples[-1]), flush=True)
    env.close()

    wall = time.perf_counter() - started
    numbers, failed = criteria(samples, args.warmup, args.tolerance)
    verdict = {
        "env_steps": batch_steps * args.envs,
        "envs": args.envs,
        "episodes": episodes,
        "full_resets": full_resets,
        "distinct_goals": len(goals),
        "seconds": round(wall, 1),
        "env_steps_per_s": round(batch_steps * args.envs / wall),
        "rayon_threads": os.environ.get("RAYON_NUM_THREADS", f"default ({os.cpu_count()} cores)"),
        **numbers,
        "failed": failed,
        "pass": not failed,
    }
    print(json.dumps(verdict, indent=2, ensure_ascii=False))
    if args.json:
        Path(args.json).parent.mkdir(parents=True, exist_ok=True)
        Path(args.json).write_text(
            json.dumps({"config": CONFIG, "verdict": verdict, "samples": samples}, indent=1)
        )
    for reason in failed:
        print(f"FAIL: {reason}", file=sys.stderr)
    return 1 if failed else 0


if __name__ == "__main__":
    sys.exit(main())
