"""The learning benchmark: the DMTF paper's Tables 1–4 on avsim's benchmarks, with seeds and paired tests.

Every cell is one (benchmark, variant, sound setting, seed): a policy trained ``--frames`` frames
from the ``--preset`` (default ``cpu-bench``: plain PPO, no learning aids) on the benchmark's train
homes and tested on its 1,000 fixed test episodes (``docs/ARCHITECTURE.md``, "Benchmarks"), as
SoundSpaces tests:

- *heard* models train with ``sounds="heard"`` (the telephone) and are tested on it in the unseen
  test homes (``test/heard``);
- *unheard* models train with ``sounds="multiple"`` (the train split's sounds) and are tested in the
  unseen test homes on the test split's sounds, never heard in training (``test/unheard``).

The fixed episodes of both settings share their starts, goals and headings, and every variant and
seed is tested on them, so comparisons are paired episode by episode. Unheard cells use
``PRESET-unheard`` where it exists (``paper-replica-unheard``: the authors' lr for that setting).
AV-WaN's cells train from its own preset (``cpu-avwan`` for ``cpu-bench``, ``paper-avwan-*`` for
``paper-*``: :data:`VARIANT_PRESETS`) on the waypoint env ``avsim/AudioGoalWaypoint-v0``, where a
frame is one waypoint decision, and are tested on the same fixed episodes.

Each cell trains into ``<out>/<benchmark>/<cell>/`` (checkpoint, TensorBoard) and writes its small
results to ``<results>/<benchmark>/<cell>/``: ``summary.json`` (the run), ``curve.json`` (its
training success rate against frames, from TensorBoard) and ``test.json`` (per-episode success, SPL,
SNA in fixed-episode order, and their summary). ``--reuse`` keeps
finished cells and resumes interrupted ones, so the grid is filled over several runs and each
finished cell can be committed as it lands. The Random and Goal Follower rows, and the waypoint
baselines' (Direction Follower, Frontier Waypoints, Supervised Waypoints, Gan et al.), are
``benchmarks/baselines.py``'s cells in the same folder (success on the goal node, as the cells).

``--tables`` rebuilds ``<results>/<benchmark>/tables.md`` from the committed results alone:

- Table 1: Random, Goal Follower, the waypoint baselines, AV-Nav, AV-WaN, DMTF; Table 2 (fusion):
  EM, EMul, Concat, SA, DMTF; Tables 3–4 (ablations): DMTF, w/o MTI, w/o PE, w/o ENSA — SR / SPL /
  SNA in %, mean ± 95 % Student-t interval over seeds;
- SR by start–goal geodesic distance;
- learning speed: per cell, the frames its training success rate took to reach 0.5 (and where it
  ended), which tells a cell that learnt late from one that never did;
- the paper's orderings (DMTF above AV-Nav, AV-WaN and the waypoint baselines, DMTF > SA > Concat >
  EM/EMul, each ablation below DMTF): the SR gap and a paired two-level bootstrap over seeds and
  episodes (``dmtf.stats``), Holm-adjusted over all of them, with a verdict.

    python benchmarks/learning.py --seeds 0,1,2 --reuse                    # the Replica-shaped grid
    python benchmarks/learning.py --benchmark mp3d --seeds 0,1,2 --reuse   # the Matterport3D-shaped one
    python benchmarks/learning.py --tables                                 # tables from docs/results
    python benchmarks/learning.py --preset cpu-bench-aided --results docs/results/aided --reuse  # aided grid
"""

from __future__ import annotations

import argparse
import itertools
import json
import sys
import time
from pathlib import Path

import numpy as np

sys.path.insert(0, str(Path(__file__).resolve().parents[1] / "python"))
from dmtf import config as C
from dmtf.stats import holm, paired_bootstrap, t_half_width

VARIANTS = [
    "av-nav",
    "mean",
    "product",
    "self-attention",
    "dmtf",
    "dmtf-wo-mti",
    "dmtf-wo-pe",
    "dmtf-wo-ensa",
    "av-wan",
]
VARIANT_PRESETS = {
    "av-wan": {
        "cpu-bench": "cpu-avwan",
        "cpu-bench-aided": "cpu-avwan-aided",
        "paper-replica": "paper-avwan-replica",
        "paper-mp3d": "paper-avwan-mp3d",
    },
}
"""Variants that train on an env of their own, with the preset their cells use for the grid's: AV-WaN
on the waypoint env with its own configs (``cpu-avwan``: cpu-bench's task, learner and budget)."""
BASELINE_ROWS = {"random": "random-goal-node", "goal-follower": "goal-follower-goal-node"}
"""Table rows that are ``benchmarks/baselines.py`` cells that do not hear (success on the goal node,
as the cells; one cell fills both sound columns). Its waypoint baselines hear: their cells are
named per sound column like this benchmark's (``direction-follower-heard-s0``) and read as such."""
LABELS = {
    "random": "Random",
    "goal-follower": "Goal Follower",
    "direction-follower": "Direction Follower",
    "frontier-waypoints": "Frontier Waypoints",
    "supervised-waypoints": "Supervised Waypoints",
    "gan": "Gan et al.",
    "av-nav": "AV-Nav (Concat)",
    "mean": "EM (mean)",
    "product": "EMul (product)",
    "self-attention": "SA (self-attention)",
    "dmtf": "DMTF",
    "dmtf-wo-mti": "DMTF w/o MTI",
    "dmtf-wo-pe": "DMTF w/o PE",
    "dmtf-wo-ensa": "DMTF w/o ENSA",
    "av-wan": "AV-WaN",
}
TABLES = [
    (
        "Table 1: baselines",
        [
            "random",
            "goal-follower",
            "direction-follower",
            "frontier-waypoints",
            "supervised-waypoints",
            "gan",
            "av-nav",
            "av-wan",
            "dmtf",
        ],
    ),
    ("Table 2: fusion strategies", ["mean", "product", "av-nav", "self-attention", "dmtf"]),
    ("Tables 3-4: ablations", ["dmtf", "dmtf-wo-mti", "dmtf-wo-pe", "dmtf-wo-ensa"]),
]
GRID_FILE = "grid.json"
"""In a results folder of one benchmark: how its cells were trained (:func:`grid_record`), so that
``--tables`` states it and a run trained otherwise cannot mix two grids in one folder."""
CURVE_FILE = "curve.json"
"""A cell's training success curve: frames, SR over the trainer's window, and its first crossing."""
CURVE_POINTS = 100
"""Points kept of a cell's curve (evenly spaced logs; the first crossing is found before thinning)."""
TRAINING_SOUNDS = {"heard": "heard", "unheard": "multiple"}
"""Each table column's training sound setting (``env.sounds``); it is also the test setting."""
COMPARISONS = [
    ("dmtf", "av-nav"),
    ("dmtf", "av-wan"),
    ("dmtf", "direction-follower"),
    ("dmtf", "frontier-waypoints"),
    ("dmtf", "supervised-waypoints"),
    ("dmtf", "gan"),
    ("dmtf", "self-attention"),
    ("self-attention", "av-nav"),
    ("av-nav", "mean"),
    ("av-nav", "product"),
    ("dmtf", "dmtf-wo-mti"),
    ("dmtf", "dmtf-wo-pe"),
    ("dmtf", "dmtf-wo-ensa"),
]
"""The paper's orderings as (better, worse) pairs: Table 1 (DMTF above every baseline that hears),
Table 2's DMTF > SA > Concat > EM/EMul, and each ablation of Tables 3–4 below full DMTF."""
DISTANCE_BINS_M = (1.0, 5.0, 10.0, 15.0, 30.0)
"""Edges of the geodesic-distance bins of the SR-by-distance table, metres."""
EPISODE_COLUMNS = ("success", "spl", "sna")
"""Per-episode values a cell keeps (in fixed-episode order)."""
ENDING_COLUMNS = ("distance_to_goal", "num_actions")
"""Per-episode values kept beside :data:`EPISODE_COLUMNS` to tell how an episode ended (where the
agent stopped, metres from the goal by geodesic; how many actions it took): no table reads them as
metrics (files written before them lack them)."""
TEST_MAX_STEPS = 500
"""SoundSpaces' episode limit, whatever the training limit."""


def grid_record(preset: str, frames: int = 0, overrides: list[str] | tuple[str, ...] = ()) -> dict:
    """What every cell of a results folder shares, as :data:`GRID_FILE` holds it: the preset, the
    training frames per cell (0: the preset's) and the ``--set`` overrides in their order. A file
    written before frames and overrides were recorded reads as the preset's, without overrides."""
    return {"preset": preset, "frames": int(frames), "set": list(overrides)}


def read_grid_record(path: Path) -> dict | None:
    """The :func:`grid_record` of a results folder's :data:`GRID_FILE` (``None``: no file yet)."""
    if not path.is_file():
        return None
    held = json.loads(path.read_text())
    return grid_record(held["preset"], held.get("frames", 0), held.get("set", ()))


def describe_grid(record: dict) -> str:
    """How a grid's cells were trained, for the tables' header."""
    text = f"preset `{record['preset']}`"
    if record["frames"]:
        text += f", {record['frames']:,} frames per cell"
    if record["set"]:
        text += ", with " + ", ".join(f"`{o}`" for o in record["set"])
    return text


def cell_name(variant: str, sounds: str, seed: int) -> str:
    return f"{variant}-{sounds}-s{seed}"


def cell_preset(preset: str, sounds: str, variant: str = "") -> str:
    """The preset of a cell: the variant's own for ``preset`` (:data:`VARIANT_PRESETS`), then
    ``PRESET-unheard`` for unheard cells where it exists (the paper's unheard runs differ, e.g. lr
    8e-5 on Replica), else that preset."""
    preset = VARIANT_PRESETS.get(variant, {}).get(preset, preset)
    return f"{preset}-unheard" if sounds == "unheard" and f"{preset}-unheard" in C.PRESETS else preset


def cell_config(args, variant: str, sounds: str, seed: int) -> C.Config:
    name = cell_preset(args.preset, sounds, variant)
    if variant in VARIANT_PRESETS and name == cell_preset(args.preset, sounds):
        raise SystemExit(
            f"{variant} trains on an env of its own, and preset {args.preset!r} has no {variant} "
            f"counterpart; known: {', '.join(VARIANT_PRESETS[variant])} (VARIANT_PRESETS)"
        )
    cfg = C.preset(name)
    C.apply_overrides(cfg, [f"env.benchmark={args.benchmark}", *args.set])
    C.apply_overrides(
        cfg,
        [
            f"model.variant={variant}",
            f"env.sounds={TRAINING_SOUNDS[sounds]}",
            f"train.seed={seed}",
            f"train.out={Path(args.out) / args.benchmark / cell_name(variant, sounds, seed)}",
            "train.eval_episodes=0",
            "train.progress=false",
            *([f"train.total_steps={args.frames}"] if args.frames else []),
        ],
    )
    return C.validate(cfg)


def results_dir(args, variant: str, sounds: str, seed: int) -> Path:
    return Path(args.results) / args.benchmark / cell_name(variant, sounds, seed)


def train_cell(args, variant: str, sounds: str, seed: int) -> dict:
    """Train one cell to its checkpoint; with ``--reuse`` a finished cell is kept and an interrupted
    one resumes from its checkpoint."""
    from dmtf.checkpoint import load_checkpoint
    from dmtf.trainer import CHECKPOINT_NAME, Trainer

    cfg = cell_config(args, variant, sounds, seed)
    summary_path = results_dir(args, variant, sounds, seed) / "summary.json"
    ck = Path(cfg.train.out) / CHECKPOINT_NAME
    done = load_checkpoint(ck)["step"] if ck.is_file() else 0
    if args.reuse and done >= cfg.train.total_steps and summary_path.is_file():
        if not (summary_path.parent / CURVE_FILE).is_file():  # a cell finished before curves were kept
            write_curve(cfg, summary_path.parent / CURVE_FILE)
        return json.loads(summary_path.read_text())
    tic = time.perf_counter()
    summary = Trainer(cfg, resume=args.reuse and done > 0).run()
    summary["seconds"] = time.perf_counter() - tic
    summary_path.parent.mkdir(parents=True, exist_ok=True)
    summary_path.write_text(json.dumps(summary, indent=1) + "\n")
    write_curve(cfg, summary_path.parent / CURVE_FILE)
    print(f"trained {variant} {sounds} seed {seed}: {summary['fps']:.0f} frames/s", flush=True)
    return summary


def write_curve(cfg: C.Config, path: Path, tb_dir: Path | None = None) -> dict | None:
    """Write the training success curve of the run trained with ``cfg`` (its TensorBoard log, or
    ``tb_dir``) to ``path``: :data:`CURVE_POINTS` points of (frames, SR) and the first frame where
    the SR reached :data:`dmtf.curves.LEARNED_SR`. None (nothing written) without a log."""
    from dmtf.curves import LEARNED_SR, first_crossing, success_curve
    from dmtf.trainer import EPISODE_WINDOW

    stages = len(cfg.aids.curriculum or ())
    tb_dir = tb_dir or Path(cfg.train.out) / "tb"
    frames, sr = success_curve(tb_dir, window=EPISODE_WINDOW, final_stage=stages)
    if not frames:
        return None
    keep = sorted(set(np.linspace(0, len(frames) - 1, min(len(frames), CURVE_POINTS)).round().astype(int)))
    curve = {
        "window_episodes": EPISODE_WINDOW,
        "threshold": LEARNED_SR,
        "first_crossing": first_crossing(frames, sr, LEARNED_SR),
        "total_frames": cfg.train.total_steps,
        "frames": [frames[i] for i in keep],
        "success": [round(sr[i], 4) for i in keep],
    }
    path.write_text(json.dumps(curve, separators=(",", ":")) + "\n")
    return curve


def test_checkpoint(cfg: C.Config, checkpoint: Path, *, episodes: int, seed: int) -> dict:
    """``checkpoint`` (trained with ``cfg``) on the first ``episodes`` fixed test episodes of the
    cell's sound setting (all 1,000 when 0), SoundSpaces' 500 steps: the summary and the per-episode
    :data:`EPISODE_COLUMNS` and :data:`ENDING_COLUMNS` in fixed-episode order."""
    import torch

    from dmtf.checkpoint import load_checkpoint
    from dmtf.envs import make_vector_env
    from dmtf.evaluate import TEST_EPISODE_COUNT, checkpoint_agent_factory, run_episodes, summarize

    factory = checkpoint_agent_factory(
        load_checkpoint(checkpoint), cfg, device=torch.device("cpu"), path=str(checkpoint), seed=seed
    )
    env = make_vector_env(cfg, split="test", extra={"max_steps": TEST_MAX_STEPS})
    try:
        rows, _ = run_episodes(env, factory(), episodes or TEST_EPISODE_COUNT, seed=seed)
    finally:
        env.close()
    return {
        "summary": {k: v for k, v in summarize(rows).items() if k in (*EPISODE_COLUMNS, "num_actions")},
        "episodes": {k: [round(float(r[k]), 4) for r in rows] for k in (*EPISODE_COLUMNS, *ENDING_COLUMNS)},
    }


def test_cell(args, variant: str, sounds: str, seed: int) -> dict:
    """The cell's ``test.json``: its checkpoint on the fixed test episodes (kept with ``--reuse``)."""
    from dmtf.trainer import CHECKPOINT_NAME

    path = results_dir(args, variant, sounds, seed) / "test.json"
    if args.reuse and path.is_file():
        return json.loads(path.read_text())
    cfg = cell_config(args, variant, sounds, seed)
    tested = test_checkpoint(
        cfg, Path(cfg.train.out) / CHECKPOINT_NAME, episodes=args.episodes, seed=seed + 1000
    )
    result = {
        "benchmark": args.benchmark,
        "variant": variant,
        "sounds": sounds,
        "seed": seed,
        "setting": f"test/{sounds}",
        **tested,
    }
    path.write_text(json.dumps(result, separators=(",", ":")) + "\n")
    return result


def run(args) -> None:
    """Train and test every requested cell."""
    import torch

    torch.set_num_threads(1)
    for seed in args.seeds:
        for sounds in args.sounds:
            for variant in args.variants:
                summary = train_cell(args, variant, sounds, seed)
                res = test_cell(args, variant, sounds, seed)
                print(
                    f"{variant} {sounds} seed {seed} ({summary.get('seconds', 0):.0f} s): "
                    f"SR {res['summary']['success']['mean']:.3f}",
                    flush=True,
                )


def collect(
    root: Path, baselines: Path | None = None
) -> dict[tuple[str, str], dict[int, dict[str, np.ndarray]]]:
    """Per (row, sound column), per seed, the per-episode columns of every tested cell under
    ``root`` (one benchmark's results folder) and of the baseline cells under ``baselines`` (another
    results folder of the same benchmark, e.g. the aided grid's beside the plain one): Random's and
    Goal Follower's fill both sound columns (the two settings' fixed episodes share their geometry,
    and those baselines do not hear), the waypoint baselines' are per sound column."""
    from dmtf.waypoint_agents import WAYPOINT_AGENTS

    def is_baseline(name: str) -> bool:
        return name in BASELINE_ROWS.values() or name.rsplit("-", 1)[0] in WAYPOINT_AGENTS

    cells: dict[tuple[str, str], dict[int, dict[str, np.ndarray]]] = {}
    found = sorted(root.glob("*-s*/test.json"))
    if baselines is not None and baselines.resolve() != root.resolve():
        found += [
            p
            for p in sorted(baselines.glob("*-s*/test.json"))
            if is_baseline(p.parent.name.rsplit("-s", 1)[0])
        ]
    for path in found:
        name, seed = path.parent.name.rsplit("-s", 1)
        data = json.loads(path.read_text())
        episodes = {k: np.asarray(v, np.float64) for k, v in data["episodes"].items() if k in EPISODE_COLUMNS}
        baseline = next((row for row, prefix in BASELINE_ROWS.items() if name == prefix), None)
        if baseline is not None:
            for sounds in TRAINING_SOUNDS:
                cells.setdefault((baseline, sounds), {})[int(seed)] = episodes
            continue
        variant, sounds = name.rsplit("-", 1)
        cells.setdefault((variant, sounds), {})[int(seed)] = episodes
    return cells


def learning_speed(root: Path) -> list[str]:
    """The learning-speed table: per variant and sound setting, each seed's frames to a training SR
    of the curves' threshold (or "not in N" frames) and its final training SR, from ``curve.json``."""
    curves: dict[tuple[str, str], dict[int, dict]] = {}
    for path in sorted(root.glob(f"*-s*/{CURVE_FILE}")):
        name, seed = path.parent.name.rsplit("-s", 1)
        variant, sounds = name.rsplit("-", 1)
        curves.setdefault((variant, sounds), {})[int(seed)] = json.loads(path.read_text())
    if not curves:
        return []
    any_curve = next(iter(next(iter(curves.values())).values()))
    threshold, window = any_curve["threshold"], any_curve["window_episodes"]

    def reached(c: dict) -> str:
        first = c["first_crossing"]
        return f"{first:,}" if first is not None else f"not in {c['total_frames']:,}"

    lines = [
        f"#### Learning speed: frames to a training SR of {threshold} (per seed)",
        "",
        f"| method | sounds | seeds | frames to SR {threshold} | final training SR |",
        "|---|---|---|---|---|",
    ]
    for variant, sounds in sorted(curves, key=lambda cell: (VARIANTS.index(cell[0]), cell[1])):
        per_seed = [curves[variant, sounds][s] for s in sorted(curves[variant, sounds])]
        seeds = ", ".join(map(str, sorted(curves[variant, sounds])))
        frames = " / ".join(reached(c) for c in per_seed)
        final = " / ".join(f"{c['success'][-1]:.2f}" for c in per_seed)
        lines.append(f"| {LABELS[variant]} | {sounds} | {seeds} | {frames} | {final} |")
    return [
        *lines,
        "",
        f"*training SR*: the success rate of the last {window} finished training episodes (train homes, "
        "the training episode limit), logged after each update; AV-WaN's frames are waypoint decisions.",
        "",
    ]


def _cell(per_seed: dict[int, dict[str, np.ndarray]], metric: str) -> str:
    values = [100 * float(e[metric].mean()) for e in per_seed.values()]
    if not values:
        return "–"
    return (
        f"{np.mean(values):.1f}"
        if len(values) == 1
        else f"{np.mean(values):.1f} ± {t_half_width(values):.1f}"
    )


def comparisons(cells: dict) -> list[str]:
    """Each ordering of :data:`COMPARISONS` per sound column: the SR gap in points and the paired
    bootstrap's p over the seeds both rows have, Holm-adjusted over every test made, and a verdict
    (holds, reversed, or cannot tell at the 5 % level)."""
    tests = {}
    for better, worse in COMPARISONS:
        for sounds in TRAINING_SOUNDS:
            a, b = cells.get((better, sounds), {}), cells.get((worse, sounds), {})
            seeds = sorted(set(a) & set(b))
            if seeds:
                sa = np.stack([a[s]["success"] for s in seeds])
                sb = np.stack([b[s]["success"] for s in seeds])
                test = paired_bootstrap(sa, sb, resamples=2000, seed=0)
                tests[(better, worse, sounds)] = {**test, "seeds": len(seeds)}
    adjusted = dict(zip(tests, holm([t["p"] for t in tests.values()]), strict=True))
    lines = [
        "#### The paper's orderings: SR gap (points), paired bootstrap p, Holm-adjusted p, verdict",
        "",
        "| ordering | " + " | ".join(TRAINING_SOUNDS) + " |",
        "|---" * (len(TRAINING_SOUNDS) + 1) + "|",
    ]
    for better, worse in COMPARISONS:
        row = []
        for sounds in TRAINING_SOUNDS:
            test = tests.get((better, worse, sounds))
            if test is None:
                row.append("–")
                continue
            p = adjusted[(better, worse, sounds)]
            verdict = "cannot tell" if p >= 0.05 else ("holds" if test["difference"] > 0 else "reversed")
            seeds = f"{test['seeds']} seed" + ("s" if test["seeds"] > 1 else "")
            row.append(f"{100 * test['difference']:+.1f} (p {test['p']:.3f}, {p:.3f}; {seeds}): {verdict}")
        lines.append(f"| {LABELS[better]} > {LABELS[worse]} | " + " | ".join(row) + " |")
    note = (
        "*seeds*: the training seeds both rows have, which the bootstrap resamples with their episodes; "
        "over one seed it resamples episodes only, so that verdict does not cover seed-to-seed spread."
    )
    return [*lines, "", note, ""]


def distance_table(cells: dict, geodesic_m: np.ndarray) -> list[str]:
    """Heard test SR (%) per start–goal geodesic-distance bin, mean over seeds."""
    bins = list(itertools.pairwise(DISTANCE_BINS_M))
    masks = [
        (geodesic_m >= lo) & (geodesic_m < hi if hi < DISTANCE_BINS_M[-1] else geodesic_m <= hi)
        for lo, hi in bins
    ]
    lines = [
        "#### Heard SR (%) by start–goal geodesic distance",
        "",
        "| method | "
        + " | ".join(f"{lo:g}–{hi:g} m ({int(m.sum())})" for (lo, hi), m in zip(bins, masks, strict=True))
        + " |",
        "|---" * (len(bins) + 1) + "|",
    ]
    for name in dict.fromkeys(n for _, rows in TABLES for n in rows):
        per_seed = cells.get((name, "heard"), {})
        if not per_seed:
            continue
        # A cell tested on the first n fixed episodes (``--episodes``) is binned on those n.
        sr = [
            np.nanmean([_bin_sr(e["success"], m) for e in per_seed.values()]) if m.any() else np.nan
            for m in masks
        ]
        lines.append(f"| {LABELS[name]} | " + " | ".join(f"{v:.1f}" for v in sr) + " |")
    return [*lines, ""]


def _bin_sr(success: np.ndarray, mask: np.ndarray) -> float:
    """SR (%) over the episodes of ``mask`` among the first ``len(success)`` (NaN if none)."""
    inside = mask[: len(success)]
    return 100 * float(success[inside].mean()) if inside.any() else np.nan


def markdown(
    cells: dict,
    benchmark: str,
    geodesic_m: np.ndarray | None,
    grid: dict | None = None,
    root: Path | None = None,
) -> str:
    """The tables in the paper's layout (SR / SPL / SNA in %, per sound column); ``grid``: how the
    cells were trained (:func:`grid_record`, default ``cpu-bench``'s); with ``root`` (the results
    folder) also the cells' learning speed."""
    trained = describe_grid(grid or grid_record("cpu-bench"))
    lines = [
        f"Benchmark `{benchmark}`, cells trained from {trained}: 1,000 fixed test episodes per "
        "setting, success = STOP on the goal node, 500 steps; *seeds*: heard / unheard cells; "
        "mean ± 95 % Student-t interval over seeds, in %. "
        "*heard*: unseen test homes, heard models on the heard sound; *unheard*: unseen test homes, "
        "models trained with the train split's sounds tested on the test split's sounds. –: cell not run.",
        "",
    ]
    for title, rows in TABLES:
        header = ["seeds"] + [f"{col} {m}" for col in TRAINING_SOUNDS for m in ("SR", "SPL", "SNA")]
        lines += [
            f"#### {title}",
            "",
            "| method | " + " | ".join(header) + " |",
            "|---" * (len(header) + 1) + "|",
        ]
        for name in rows:
            seeds = " / ".join(str(len(cells.get((name, s), {}))) for s in TRAINING_SOUNDS)
            row = [seeds] + [
                _cell(cells.get((name, s), {}), m) for s in TRAINING_SOUNDS for m in EPISODE_COLUMNS
            ]
            lines.append(f"| {LABELS[name]} | " + " | ".join(row) + " |")
        lines.append("")
    if geodesic_m is not None:
        lines += distance_table(cells, geodesic_m)
    if root is not None:
        lines += learning_speed(root)
    return "\n".join(lines + comparisons(cells))


def fixed_geodesics(benchmark: str) -> np.ndarray | None:
    """The geodesic distances of the benchmark's fixed test episodes (None without avsim)."""
    try:
        import avsim
    except ImportError:
        return None
    episodes = avsim.replayed_episodes({"benchmark": benchmark, "split": "test"})
    return np.asarray([e["geodesic_distance_m"] for e in episodes], np.float64)


def main(argv: list[str] | None = None) -> int:
    ap = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    ap.add_argument("--benchmark", default="replica", choices=("replica", "mp3d"))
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
        "--episodes", type=int, default=0, help="test episodes per cell (0: all 1,000 fixed ones)"
    )
    ap.add_argument("--variants", type=lambda s: s.split(","), default=VARIANTS)
    ap.add_argument("--set", action="append", default=[], metavar="KEY=VALUE", help="config override")
    ap.add_argument("--out", default="runs/learning", help="checkpoints and logs")
    ap.add_argument("--results", default="docs/results", help="the small JSON the tables are built from")
    ap.add_argument(
        "--baselines",
        default="docs/results",
        help="where the baselines' cells are (baselines.py: Random, Goal Follower, the waypoint agents)",
    )
    ap.add_argument("--tables", action="store_true", help="only rebuild tables.md from --results")
    ap.add_argument("--reuse", action="store_true", help="keep finished cells, resume interrupted ones")
    args = ap.parse_args(argv)
    bad = [s for s in args.sounds if s not in TRAINING_SOUNDS] + [
        v for v in args.variants if v not in VARIANTS
    ]
    if bad:
        ap.error(f"unknown sounds or variants {bad}; sounds: heard, unheard; variants: {', '.join(VARIANTS)}")
    root = Path(args.results) / args.benchmark
    grid_file = root / GRID_FILE
    recorded = read_grid_record(grid_file)
    asked = grid_record(args.preset, args.frames, args.set)
    if not args.tables:
        differ = [k for k in asked if recorded is not None and recorded[k] != asked[k]]
        if differ:
            ap.error(
                f"{root} holds cells trained with "
                + ", ".join(f"{k} {recorded[k]!r}" for k in differ)
                + f" ({grid_file}); this run asks for "
                + ", ".join(f"{k} {asked[k]!r}" for k in differ)
                + ", which would mix two grids in one folder: give it another --results"
            )
        for variant, sounds in itertools.product(args.variants, args.sounds):
            cell_config(args, variant, sounds, args.seeds[0])  # every cell's config, before any training
        root.mkdir(parents=True, exist_ok=True)
        grid_file.write_text(json.dumps(asked) + "\n")
        run(args)
    root.mkdir(parents=True, exist_ok=True)
    baselines = Path(args.baselines) / args.benchmark
    cells = collect(root, baselines)
    table = markdown(cells, args.benchmark, fixed_geodesics(args.benchmark), recorded or asked, root)
    (root / "tables.md").write_text(table + "\n")
    print(table)
    return 0


if __name__ == "__main__":
    sys.exit(main())
