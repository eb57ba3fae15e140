"""The learning benchmark: every policy variant trained on the same budget and seeds, then tested on the
test split with heard and unheard sounds, tabulated in the DMTF paper's layout.

Each variant trains ``--frames`` frames per seed from the ``cpu-default`` preset (plus ``--set``
overrides) on the train split with the heard sound, then runs ``--episodes`` episodes per setting:
``train/heard`` (new episodes in the training scenes: what a CPU budget can show), ``test/heard``
(unseen test scenes, ``sounds="heard"``) and ``test/unheard`` (unseen scenes, ``sounds="multiple"``:
test-split sounds never heard in training). The random agent is the untrained baseline. Tables:

- Table 1: Random, AV-Nav, DMTF
- Table 2 (fusion): EM (mean), EMul (product), Concat (AV-Nav), SA (self-attention), DMTF
- Tables 3–4 (ablations): DMTF, w/o MTI, w/o PE, w/o ENSA

    python benchmarks/learning.py --frames 20000 --seeds 0 --episodes 20 --out runs/learning --jobs 2
    python benchmarks/learning.py --preset paper-replica --frames 30000000 --seeds 0,1,2   # GPU scale
"""

from __future__ import annotations

import argparse
import concurrent.futures
import json
import multiprocessing
import sys
import time
from pathlib import Path

import numpy as np
import torch

sys.path.insert(0, str(Path(__file__).resolve().parents[1] / "python"))
from dmtf import config as C
from dmtf.agents import RandomAgent
from dmtf.checkpoint import load_checkpoint
from dmtf.evaluate import checkpoint_agent_factory, evaluate
from dmtf.trainer import CHECKPOINT_NAME, Trainer

VARIANTS = [
    "av-nav",
    "mean",
    "product",
    "self-attention",
    "dmtf",
    "dmtf-wo-mti",
    "dmtf-wo-pe",
    "dmtf-wo-ensa",
]
LABELS = {
    "random": "Random",
    "av-nav": "AV-Nav (Concat)",
    "mean": "EM (mean)",
    "product": "EMul (product)",
    "self-attention": "SA (self-attention)",
    "dmtf": "DMTF",
    "dmtf-wo-mti": "DMTF w/o MTI",
    "dmtf-wo-pe": "DMTF w/o PE",
    "dmtf-wo-ensa": "DMTF w/o ENSA",
}
TABLES = [
    ("Table 1: baselines", ["random", "av-nav", "dmtf"]),
    ("Table 2: fusion strategies", ["mean", "product", "av-nav", "self-attention", "dmtf"]),
    ("Tables 3-4: ablations", ["dmtf", "dmtf-wo-mti", "dmtf-wo-pe", "dmtf-wo-ensa"]),
]
SETTINGS = ["train/heard", "test/heard", "test/unheard"]
SETTING_LABELS = {"train/heard": "seen scenes", "test/heard": "heard", "test/unheard": "unheard"}


def _config(args, variant: str, seed: int) -> C.Config:
    cfg = C.preset(args.preset)
    C.apply_overrides(cfg, args.set)
    C.apply_overrides(
        cfg,
        [
            f"model.variant={variant}",
            f"train.seed={seed}",
            f"train.total_steps={args.frames}",
            f"train.out={args.out}/{variant}-s{seed}",
            "train.eval_episodes=0",
            "train.progress=false",
        ],
    )
    return C.validate(cfg)


def _test(cfg: C.Config, make_agent, episodes: int, seed: int) -> dict:
    results = evaluate(cfg, make_agent, ["train"], ["heard"], episodes, seed=seed + 1000)
    return results | evaluate(cfg, make_agent, ["test"], ["heard", "multiple"], episodes, seed=seed + 1000)


def _finished(cfg: C.Config) -> bool:
    ck = Path(cfg.train.out) / CHECKPOINT_NAME
    return ck.is_file() and load_checkpoint(ck)["step"] >= cfg.train.total_steps


def _train(args, variant: str, seed: int) -> dict:
    """Train one (variant, seed) to its checkpoint (skipped with --reuse when it is finished)."""
    torch.set_num_threads(1)
    cfg = _config(args, variant, seed)
    summary_path = Path(cfg.train.out) / "summary.json"
    if args.reuse and _finished(cfg) and summary_path.is_file():
        return json.loads(summary_path.read_text())
    tic = time.perf_counter()
    summary = Trainer(cfg).run()
    summary["seconds"] = time.perf_counter() - tic
    summary_path.write_text(json.dumps(summary, indent=2))
    print(f"trained {variant} seed {seed}: {summary['fps']:.0f} frames/s", flush=True)
    return summary


def run(args) -> dict:
    jobs = [(variant, seed) for seed in args.seeds for variant in args.variants]
    if args.jobs > 1:
        # Separate processes (spawned: a forked child would inherit rayon's pool without its threads).
        # Each trainer's update runs on one thread, so two jobs keep both cores of a 2-core box busy.
        ctx = multiprocessing.get_context("spawn")
        with concurrent.futures.ProcessPoolExecutor(args.jobs, mp_context=ctx) as pool:
            summaries = list(pool.map(_train, [args] * len(jobs), *zip(*jobs, strict=True)))
    else:
        summaries = [_train(args, variant, seed) for variant, seed in jobs]
    results: dict[str, list[dict]] = {}
    for seed in args.seeds:
        cfg = _config(args, "av-nav", seed)
        results.setdefault("random", []).append(
            _test(cfg, lambda s=seed: RandomAgent(s), args.episodes, seed)
        )
    for (variant, seed), summary in zip(jobs, summaries, strict=True):
        cfg = _config(args, variant, seed)
        path = Path(cfg.train.out) / CHECKPOINT_NAME
        agent = checkpoint_agent_factory(
            load_checkpoint(path), cfg, torch.device("cpu"), str(path), False, seed
        )
        res = _test(cfg, agent, args.episodes, seed)
        res["train"] = {k: summary.get(k) for k in ("seconds", "fps", "env_time_share", "episodes")}
        results.setdefault(variant, []).append(res)
        (Path(args.out) / "results.json").write_text(json.dumps(results, indent=2))
        print(variant, seed, json.dumps({k: v for k, v in res.items() if k != "train"})[:300], flush=True)
    return results


def _cell(runs: list[dict], setting: str, metric: str, scale: float = 100.0) -> str:
    values = [r[setting][metric]["mean"] for r in runs if setting in r and metric in r[setting]]
    if not values:
        return "n/a"
    mean = scale * float(np.mean(values))
    return f"{mean:.1f}" if len(values) == 1 else f"{mean:.1f} ± {scale * float(np.std(values)):.1f}"


def markdown(results: dict, args) -> str:
    lines = [
        f"Budget: {args.frames:,} training frames per variant and seed, seeds {args.seeds}, "
        f"{args.episodes} test episodes per setting; preset `{args.preset}` "
        f"with {args.set or 'no overrides'}. "
        "SR / SPL / SNA in %; *seen scenes*: new episodes in the training scenes, heard sound; "
        "*heard* / *unheard*: the unseen test scenes; DTG: mean distance to the goal at the end of an "
        "episode in metres (what separates methods before they succeed).",
        "",
    ]
    for title, rows in TABLES:
        header = [f"{SETTING_LABELS[s]} {m}" for s in SETTINGS for m in ("SR", "SPL", "SNA")]
        header += [f"{SETTING_LABELS[s]} DTG" for s in SETTINGS]
        lines += [
            f"#### {title}",
            "",
            "| method | " + " | ".join(header) + " |",
            "|---" * (len(header) + 1) + "|",
        ]
        for name in rows:
            if name not in results:
                continue
            cells = [_cell(results[name], s, m) for s in SETTINGS for m in ("success", "spl", "sna")]
            cells += [_cell(results[name], s, "distance_to_goal", scale=1.0) for s in SETTINGS]
            lines.append(f"| {LABELS[name]} | " + " | ".join(cells) + " |")
        lines.append("")
    return "\n".join(lines)


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    ap.add_argument("--preset", default="cpu-default")
    ap.add_argument("--frames", type=int, default=20_000, help="training frames per variant and seed")
    ap.add_argument("--seeds", type=lambda s: [int(x) for x in s.split(",")], default=[0])
    ap.add_argument("--episodes", type=int, default=20, help="test episodes per setting")
    ap.add_argument("--variants", type=lambda s: s.split(","), default=VARIANTS)
    ap.add_argument("--set", action="append", default=[], metavar="KEY=VALUE", help="config override")
    ap.add_argument("--out", default="runs/learning")
    ap.add_argument("--reuse", action="store_true", help="re-test finished checkpoints in --out, no training")
    ap.add_argument("--jobs", type=int, default=1, help="variants trained at once, in separate processes")
    args = ap.parse_args()
    torch.set_num_threads(1)
    Path(args.out).mkdir(parents=True, exist_ok=True)
    results = run(args)
    table = markdown(results, args)
    (Path(args.out) / "results.json").write_text(json.dumps(results, indent=2))
    (Path(args.out) / "tables.md").write_text(table)
    print(table)


if __name__ == "__main__":
    main()
