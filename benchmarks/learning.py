"""The learning benchmark: the DMTF paper's Tables 1–4 at CPU scale, with seeds and intervals.

Every cell is one (variant, sound setting, seed): a policy trained ``--frames`` frames from the
``--preset`` (default ``cpu-bench``) and tested on new episodes, following SoundSpaces' protocol:

- *heard* models train with ``sounds="heard"`` (the telephone) and are tested on it in the unseen
  test scenes (``test/heard``) and in new episodes of their training scenes (``train/heard``,
  "seen scenes": what a CPU budget can show first);
- *unheard* models train with ``sounds="multiple"`` (the train split's sounds) and are tested in the
  unseen test scenes on the test split's sounds, never heard in training (``test/unheard``).

Unheard cells use ``PRESET-unheard`` where it exists (``paper-replica-unheard``: the authors' lr
for that setting). The random agent is the untrained baseline. Each cell writes
``<out>/<variant>-<sounds>-s<seed>/`` (checkpoint, ``summary.json``, ``test.json``); ``--reuse`` keeps
finished cells and resumes interrupted ones, so the grid can be filled over several runs. Tables
(mean ± 95 % interval over seeds, Student's t):

- Table 1: Random, AV-Nav, DMTF
- Table 2 (fusion): EM (mean), EMul (product), Concat (AV-Nav), SA (self-attention), DMTF
- Tables 3–4 (ablations): DMTF, w/o MTI, w/o PE, w/o ENSA
- the paper's orderings (DMTF > AV-Nav, DMTF > SA > Concat > EM/EMul, each ablation below DMTF):
  the SR gap and Welch's t-test over seeds, Holm-adjusted over all of them

    python benchmarks/learning.py --seeds 0,1,2 --reuse                       # the CPU grid
    python benchmarks/learning.py --variants av-nav,dmtf --sounds heard --seeds 0 --reuse
    python benchmarks/learning.py --preset paper-replica --seeds 0,1,2 --reuse  # GPU scale (60M frames)
"""

from __future__ import annotations

import argparse
import json
import math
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
TRAINING_SOUNDS = {"heard": "heard", "unheard": "multiple"}
"""Each table column's training sound setting (``env.sounds``)."""
TESTS = {"heard": [("train", "heard"), ("test", "heard")], "unheard": [("test", "multiple")]}
"""Each column's test settings (split, sounds): SoundSpaces' protocol."""
COLUMNS = [("train/heard", "seen scenes"), ("test/heard", "heard"), ("test/unheard", "unheard")]
"""Result keys and their column names in the tables."""
COMPARISONS = [
    ("dmtf", "av-nav"),
    ("dmtf", "self-attention"),
    ("self-attention", "av-nav"),
    ("av-nav", "mean"),
    ("av-nav", "product"),
    ("dmtf", "dmtf-wo-mti"),
    ("dmtf", "dmtf-wo-pe"),
    ("dmtf", "dmtf-wo-ensa"),
]
"""The paper's orderings as (better, worse) pairs: Table 1, Table 2's DMTF > SA > Concat > EM/EMul,
and each ablation of Tables 3–4 below full DMTF."""
T_975 = {2: 12.706, 3: 4.303, 4: 3.182, 5: 2.776, 6: 2.571, 8: 2.365, 10: 2.262}
"""Student's t quantile 0.975 by number of seeds (n − 1 degrees of freedom)."""


def cell_dir(args, variant: str, sounds: str, seed: int) -> Path:
    return Path(args.out) / f"{variant}-{sounds}-s{seed}"


def cell_preset(preset: str, sounds: str) -> str:
    """The preset of a cell: ``PRESET-unheard`` for unheard cells where it exists (the paper's
    unheard runs differ, e.g. lr 8e-5 on Replica), else ``preset``."""
    return f"{preset}-unheard" if sounds == "unheard" and f"{preset}-unheard" in C.PRESETS else preset


def cell_config(args, variant: str, sounds: str, seed: int) -> C.Config:
    cfg = C.preset(cell_preset(args.preset, sounds))
    C.apply_overrides(cfg, args.set)
    C.apply_overrides(
        cfg,
        [
            *([f"model.variant={variant}"] if variant != "random" else []),
            f"env.sounds={TRAINING_SOUNDS[sounds]}",
            f"train.seed={seed}",
            f"train.out={cell_dir(args, variant, sounds, seed)}",
            "train.eval_episodes=0",
            "train.progress=false",
            *([f"train.total_steps={args.frames}"] if args.frames else []),
        ],
    )
    return C.validate(cfg)


def _trained_steps(cfg: C.Config) -> int:
    ck = Path(cfg.train.out) / CHECKPOINT_NAME
    return load_checkpoint(ck)["step"] if ck.is_file() else 0


def train_cell(args, variant: str, sounds: str, seed: int) -> dict:
    """Train one cell to its checkpoint; with ``--reuse`` a finished cell is kept and an interrupted
    one resumes from its checkpoint."""
    cfg = cell_config(args, variant, sounds, seed)
    summary_path = Path(cfg.train.out) / "summary.json"
    done = _trained_steps(cfg)
    if args.reuse and done >= cfg.train.total_steps and summary_path.is_file():
        return json.loads(summary_path.read_text())
    tic = time.perf_counter()
    summary = Trainer(cfg, resume=args.reuse and done > 0).run()
    summary["seconds"] = time.perf_counter() - tic
    summary_path.write_text(json.dumps(summary, indent=2))
    print(f"trained {variant} {sounds} seed {seed}: {summary['fps']:.0f} frames/s", flush=True)
    return summary


def test_cell(args, variant: str, sounds: str, seed: int, make_agent) -> dict:
    """The cell's test results (``test.json``; kept with ``--reuse``)."""
    cfg = cell_config(args, variant, sounds, seed)
    path = Path(cfg.train.out) / "test.json"
    if args.reuse and path.is_file():
        return json.loads(path.read_text())
    results: dict = {}
    for split, test_sounds in TESTS[sounds]:
        split_cfg = C.from_dict(cfg.to_dict())
        if split != C.check_env(cfg.env)["split"]:  # unseen scenes: more of them than the few trained on
            split_cfg.env.kwargs["num_scenes"] = cfg.train.eval_scenes
        results |= evaluate(
            split_cfg,
            make_agent,
            splits=[split],
            sounds=[test_sounds],
            episodes=args.episodes,
            seed=seed + 1000,
        )
    path.parent.mkdir(parents=True, exist_ok=True)
    path.write_text(json.dumps(results, indent=2))
    return results


def run(args) -> None:
    """Fill every requested cell (random agent first: it needs no training)."""
    torch.set_num_threads(1)
    for seed in args.seeds:
        for sounds in args.sounds:
            test_cell(args, "random", sounds, seed, lambda s=seed: RandomAgent(s))
    for seed in args.seeds:
        for sounds in args.sounds:
            for variant in args.variants:
                summary = train_cell(args, variant, sounds, seed)
                cfg = cell_config(args, variant, sounds, seed)
                ck_path = Path(cfg.train.out) / CHECKPOINT_NAME
                agent = checkpoint_agent_factory(
                    load_checkpoint(ck_path), cfg, device=torch.device("cpu"), path=str(ck_path), seed=seed
                )
                res = test_cell(args, variant, sounds, seed, agent)
                print(
                    f"{variant} {sounds} seed {seed} ({summary['seconds']:.0f} s):", _brief(res), flush=True
                )


def collect(out: Path) -> dict[str, list[dict]]:
    """Every tested cell under ``out`` (this run's and earlier ones'), as per variant a list of one
    result dict per seed (its heard and unheard cells merged)."""
    per_seed: dict[str, dict[int, dict]] = {}
    for path in sorted(out.glob("*-s*/test.json")):
        variant, _sounds, seed = path.parent.name.rsplit("-", 2)
        per_seed.setdefault(variant, {}).setdefault(int(seed[1:]), {}).update(json.loads(path.read_text()))
    return {name: list(seeds.values()) for name, seeds in per_seed.items()}


def _brief(res: dict) -> str:
    return ", ".join(f"{k} SR {v['success']['mean']:.2f}" for k, v in res.items() if "success" in v)


def interval(values: list[float]) -> tuple[float, float]:
    """Mean and 95 % half-width over seeds (Student's t; 0 for one seed)."""
    n = len(values)
    mean = float(np.mean(values))
    if n < 2:
        return mean, 0.0
    t = T_975.get(n, 1.96)
    return mean, t * float(np.std(values, ddof=1)) / math.sqrt(n)


def _percent(runs: list[dict], setting: str, metric: str) -> list[float]:
    """One value per seed that has ``setting``: the metric's mean over the test episodes, in %."""
    return [100.0 * r[setting][metric]["mean"] for r in runs if setting in r and metric in r[setting]]


def _cell(runs: list[dict], setting: str, metric: str) -> str:
    values = _percent(runs, setting, metric)
    if not values:
        return "–"
    mean, half = interval(values)
    return f"{mean:.1f}" if len(values) == 1 else f"{mean:.1f} ± {half:.1f}"


def holm(p_values: list[float]) -> list[float]:
    """Holm–Bonferroni adjusted p-values (same order as given): the k-th smallest of m is
    multiplied by m − k + 1, and the adjusted values are made non-decreasing in that order."""
    order = sorted(range(len(p_values)), key=lambda i: p_values[i])
    adjusted = [1.0] * len(p_values)
    running = 0.0
    for rank, i in enumerate(order):
        running = max(running, min(1.0, (len(p_values) - rank) * p_values[i]))
        adjusted[i] = running
    return adjusted


def comparisons(results: dict[str, list[dict]]) -> list[str]:
    """Each ordering of :data:`COMPARISONS` per column: the SR gap in points and Welch's t-test over
    the per-seed SRs (two-sided p, and Holm-adjusted over every test in the table)."""
    from scipy import stats

    tests = {}
    for better, worse in COMPARISONS:
        for key, _ in COLUMNS:
            a, b = (_percent(results.get(name, []), key, "success") for name in (better, worse))
            if len(a) >= 2 and len(b) >= 2:
                welch = stats.ttest_ind(a, b, equal_var=False)
                tests[(better, worse, key)] = (np.mean(a) - np.mean(b), float(welch.pvalue))
    adjusted = dict(zip(tests, holm([p for _, p in tests.values()]), strict=True))
    header = [label for _, label in COLUMNS]
    lines = [
        "#### The paper's orderings: SR gap (points), Welch's p over seeds, Holm-adjusted p",
        "",
        "| ordering | " + " | ".join(header) + " |",
        "|---" * (len(header) + 1) + "|",
    ]
    for better, worse in COMPARISONS:
        cells = []
        for key, _ in COLUMNS:
            if (better, worse, key) in tests:
                gap, p = tests[(better, worse, key)]
                cells.append(f"{gap:+.1f} (p {p:.3f}, {adjusted[(better, worse, key)]:.2f})")
            else:
                cells.append("–")
        lines.append(f"| {LABELS[better]} > {LABELS[worse]} | " + " | ".join(cells) + " |")
    lines.append("")
    return lines


def markdown(results: dict[str, list[dict]], args) -> str:
    """The tables in the paper's layout (SR / SPL / SNA in %, per column)."""
    cfg = cell_config(args, "dmtf", args.sounds[0], args.seeds[0])
    lines = [
        f"Budget: {cfg.train.total_steps:,} training frames per cell, preset `{args.preset}` "
        f"({', '.join(args.set) or 'no overrides'}), {args.episodes} test episodes per setting and seed; "
        "*seeds*: how many seeds each row's heard / unheard cells have; "
        "mean ± 95 % interval over seeds (Student's t), in %. *seen scenes*: new "
        "episodes in the training scenes (heard models); *heard*: unseen test scenes, heard models on "
        "the heard sound; *unheard*: unseen test scenes, models trained with the train split's sounds "
        "tested on the test split's sounds. –: cell not run.",
        "",
    ]
    for title, rows in TABLES:
        header = ["seeds"] + [f"{label} {m}" for _, label in COLUMNS for m in ("SR", "SPL", "SNA")]
        lines += [
            f"#### {title}",
            "",
            "| method | " + " | ".join(header) + " |",
            "|---" * (len(header) + 1) + "|",
        ]
        for name in rows:
            runs = results.get(name, [])
            seeds = [sum(key in r for r in runs) for key in ("test/heard", "test/unheard")]
            cells = [" / ".join(map(str, seeds))]
            cells += [_cell(runs, key, m) for key, _ in COLUMNS for m in ("success", "spl", "sna")]
            lines.append(f"| {LABELS[name]} | " + " | ".join(cells) + " |")
        lines.append("")
    return "\n".join(lines + comparisons(results))


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    ap.add_argument(
        "--preset",
        default="cpu-bench",
        help="config preset of every cell; unheard cells use PRESET-unheard where it exists "
        "(default: %(default)s)",
    )
    ap.add_argument("--frames", type=int, default=0, help="training frames per cell (0: the preset's)")
    ap.add_argument("--seeds", type=lambda s: [int(x) for x in s.split(",")], default=[0, 1, 2])
    ap.add_argument(
        "--sounds", type=lambda s: s.split(","), default=list(TRAINING_SOUNDS), help="heard,unheard"
    )
    ap.add_argument(
        "--episodes", type=int, default=100, help="test episodes per setting (default: %(default)s)"
    )
    ap.add_argument("--variants", type=lambda s: s.split(","), default=VARIANTS)
    ap.add_argument("--set", action="append", default=[], metavar="KEY=VALUE", help="config override")
    ap.add_argument("--out", default="runs/learning")
    ap.add_argument("--tables", action="store_true", help="only rewrite tables.md from the cells in --out")
    ap.add_argument(
        "--reuse", action="store_true", help="keep finished cells in --out, resume interrupted ones"
    )
    args = ap.parse_args()
    bad = [s for s in args.sounds if s not in TRAINING_SOUNDS] + [
        v for v in args.variants if v not in VARIANTS
    ]
    if bad:
        ap.error(f"unknown sounds or variants {bad}; sounds: heard, unheard; variants: {', '.join(VARIANTS)}")
    Path(args.out).mkdir(parents=True, exist_ok=True)
    if not args.tables:
        run(args)
    results = collect(Path(args.out))
    table = markdown(results, args)
    (Path(args.out) / "results.json").write_text(json.dumps(results, indent=2))
    (Path(args.out) / "tables.md").write_text(table)
    print(table)


if __name__ == "__main__":
    main()
