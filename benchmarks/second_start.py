"""How much sooner a second ``scripts/train.sh`` start reaches its first update (the persistent
cache of traced fields: `docs/ARCHITECTURE.md`, "Caches").

Each pair of runs gets a fresh, empty ``env.cache_dir``: the first start traces every acoustic
field its first rollout needs and writes it there, the second reads them back. Both train one
rollout and one update (no final evaluation). The time to the first update runs from launching
``bash scripts/train.sh`` (bootstrap, imports, env, first rollout) to the moment the first PPO
update begins (``first_update_at`` in the run's ``summary.json``).

    python benchmarks/second_start.py                          # cpu-default, 2 pairs
    python benchmarks/second_start.py --preset paper-replica --repeats 1
"""

from __future__ import annotations

import argparse
import json
import subprocess
import sys
import tempfile
import time
from pathlib import Path

from machine import describe

ROOT = Path(__file__).resolve().parents[1]


def frames_per_update(preset: str) -> int:
    """One rollout of ``preset``: envs × steps per rollout."""
    sys.path.insert(0, str(ROOT / "python"))
    from dmtf.config import preset as load_preset

    cfg = load_preset(preset)
    return cfg.env.num_envs * cfg.ppo.num_steps


def start(preset: str, frames: int, cache: Path, out: Path) -> dict[str, float]:
    """One ``train.sh`` start; seconds to its first update and to its exit, and the cache's files."""
    command = [
        "bash", "scripts/train.sh", "--preset", preset, "--total-steps", str(frames),
        "--set", "train.eval_episodes=0", "--set", "train.progress=false",
        "--set", f"env.cache_dir={cache}", "--set", f"train.out={out}",
    ]  # fmt: skip
    launched = time.time()
    subprocess.run(command, cwd=ROOT, check=True, stdout=subprocess.DEVNULL)
    ended = time.time()
    summary = json.loads((out / "summary.json").read_text())
    return {
        "first_update_s": summary["first_update_at"] - launched,
        "wall_s": ended - launched,
        "cache_files": len([p for p in cache.rglob("*") if p.is_file()]),
    }


def main() -> int:
    fmt = argparse.RawDescriptionHelpFormatter
    parser = argparse.ArgumentParser(description=__doc__, formatter_class=fmt)
    parser.add_argument("--preset", default="cpu-default")
    parser.add_argument("--repeats", type=int, default=2, help="pairs of (cold, warm) starts")
    args = parser.parse_args()
    print(describe())
    frames = frames_per_update(args.preset)
    print(f"preset {args.preset}: one rollout of {frames} frames and one update per start")
    print("| pair | start | cache files after | to first update (s) | to exit (s) |")
    print("|---|---|---:|---:|---:|")
    ratios = []
    for pair in range(args.repeats):
        with tempfile.TemporaryDirectory(prefix="avsim-second-start-") as tmp:
            cache = Path(tmp) / "cache"
            runs = {name: start(args.preset, frames, cache, Path(tmp) / name) for name in ("first", "second")}
        for name, r in runs.items():
            times = f"{r['first_update_s']:.2f} | {r['wall_s']:.2f}"
            print(f"| {pair + 1} | {name} | {r['cache_files']} | {times} |")
        ratios.append(runs["first"]["first_update_s"] / runs["second"]["first_update_s"])
    print("second start reaches its first update " + " / ".join(f"{r:.2f}×" for r in ratios) + " sooner")
    return 0


if __name__ == "__main__":
    sys.exit(main())
