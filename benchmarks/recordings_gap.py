"""How much SR an unheard-trained policy loses on real recordings against the bank's unseen sounds.

The unheard cells of ``benchmarks/learning.py`` (default: DMTF, ``cpu-bench``, seeds 0–2, trained with
the train split's sounds in the benchmark's train homes) are tested on the first ``--episodes``
fixed test episodes of the unseen test homes three times, with the same starts, goals and seeds:

- ``bank``: the bank's test-split sounds, never heard in training (the ``unheard`` setting);
- ``short`` / ``long``: the HELD-OUT recordings of ``benchmarks/recordings.py install``, short clips
  (looped as SoundSpaces loops them) and longer recordings, through ``sounds="files"``.

Per setting: SR, SPL, SNA per seed; the gap to ``bank`` (points) per seed, its mean with the
Student-t interval over seeds and a paired two-level bootstrap over seeds and episodes. Results go to
``<results>/<benchmark>/recordings/<variant>-unheard-s<seed>.json`` (per-episode success, SPL, SNA).

    python benchmarks/recordings.py install                  # once: the recordings test set
    python benchmarks/learning.py --variants dmtf --sounds unheard --seeds 0,1,2 --reuse
    python benchmarks/recordings_gap.py --seeds 0,1,2 --episodes 100 --reuse
"""

from __future__ import annotations

import argparse
import json
import sys
from pathlib import Path
from types import SimpleNamespace

import numpy as np

sys.path.insert(0, str(Path(__file__).resolve().parent))
sys.path.insert(0, str(Path(__file__).resolve().parents[1] / "python"))
import learning
import recordings
from dmtf.stats import paired_bootstrap, t_half_width

SETTINGS = ("bank", "short", "long")
"""Test sounds: the bank's test split, the held-out short clips, the held-out longer recordings."""
HELD_OUT = {"short": "held_out_short", "long": "held_out_long"}
"""The recordings' ``sound_dir`` folder per setting, under the install root."""
EPISODES = 100
"""Fixed test episodes per setting unless ``--episodes`` says otherwise (the issue's protocol)."""
STOP_DISTANCES_M = (1.0, 3.0)
"""Where a failed episode's STOP fell, metres from the goal (geodesic): within SoundSpaces'
``SUCCESS_DISTANCE`` of 1.0 m (near, on the wrong node), within 3 m, or farther."""


def results_folder(name: str, episodes: int) -> str:
    """The folder of ``name``'s per-seed results at ``episodes`` test episodes per setting: ``name``
    at the default count, ``name-<episodes>`` otherwise, so a longer test never overwrites (or is
    read back as) the default one."""
    return name if episodes == EPISODES else f"{name}-{episodes}"


def files_config(args, seed: int, sound_dir: Path | None):
    """The unheard cell's config of ``seed``, its test sounds the WAVs of ``sound_dir/test/``
    (``None``: the bank's test-split sounds)."""
    cell = SimpleNamespace(**{**vars(args), "frames": 0})
    cfg = learning.cell_config(cell, args.variant, "unheard", seed)
    if sound_dir is not None:
        cfg.env.kwargs = {
            **cfg.env.kwargs,
            "split": "test",  # the recordings are a test split only (sound_dir/test/)
            "sounds": "files",
            "sound_dir": str(sound_dir),
        }
    return cfg


def test_sounds(args, seed: int, sound_dir: Path | None) -> dict[str, list[float]]:
    """Per-episode columns of the cell's checkpoint on the WAVs of ``sound_dir/test/`` (``None``:
    the bank's test-split sounds), on the first ``args.episodes`` fixed test episodes."""
    from dmtf.trainer import CHECKPOINT_NAME

    cfg = files_config(args, seed, sound_dir)
    tested = learning.test_checkpoint(
        cfg, Path(cfg.train.out) / CHECKPOINT_NAME, episodes=args.episodes, seed=seed + 1000
    )
    return tested["episodes"]


def parser(description: str) -> argparse.ArgumentParser:
    """The options of a test of the unheard cells on recordings (this script's and its kin's)."""
    ap = argparse.ArgumentParser(
        description=description, formatter_class=argparse.RawDescriptionHelpFormatter
    )
    ap.add_argument("--benchmark", default="replica", choices=("replica", "mp3d"))
    ap.add_argument("--preset", default="cpu-bench")
    ap.add_argument("--variant", default="dmtf")
    ap.add_argument("--seeds", type=lambda s: [int(x) for x in s.split(",")], default=[0, 1, 2])
    ap.add_argument("--episodes", type=positive, default=EPISODES, help="fixed test episodes per setting")
    ap.add_argument("--recordings", default=str(recordings.DEFAULT_ROOT), help="the install root")
    ap.add_argument("--set", action="append", default=[], metavar="KEY=VALUE")
    ap.add_argument("--out", default="runs/learning", help="where learning.py trained the cells")
    ap.add_argument("--results", default="docs/results")
    ap.add_argument("--reuse", action="store_true", help="keep tested seeds")
    ap.add_argument(
        "--against",
        metavar="RESULTS",
        help="also compare, setting by setting, with the same seeds' cells of another --results "
        "folder (e.g. trained without sound colouring), tested on the same episodes",
    )
    return ap


def main(argv: list[str] | None = None) -> int:
    ap = parser(__doc__)
    args = ap.parse_args(argv)
    if not recordings.installed(Path(args.recordings)):
        ap.error(f"no recordings under {args.recordings}: run `python benchmarks/recordings.py install`")

    sound_dirs = {s: None if s == "bank" else Path(args.recordings) / HELD_OUT[s] for s in SETTINGS}
    per_seed = test_seeds(args, results_folder("recordings", args.episodes), sound_dirs)
    print(table(per_seed, args.episodes))
    endings = endings_table(per_seed)
    if endings:
        print()
        print(endings)
    if args.against:
        before = Path(args.against) / args.benchmark / results_folder("recordings", args.episodes)
        other = {
            s: json.loads((before / f"{args.variant}-unheard-s{s}.json").read_text())["settings"]
            for s in args.seeds
        }
        print()
        print(change_table(per_seed, other, args.results, args.against))
    return 0


def change_table(
    per_seed: dict[int, dict[str, dict[str, list[float]]]],
    other: dict[int, dict[str, dict[str, list[float]]]],
    name: str,
    other_name: str,
) -> str:
    """SR of ``per_seed``'s cells against ``other``'s (same seeds, settings and episodes): the change
    in points (mean ± t interval over seeds) and the paired two-level bootstrap p."""
    seeds = sorted(per_seed)
    lines = [
        f"SR change, {name} against {other_name} ({len(seeds)} seeds, the same episodes)",
        "",
        f"| test sounds | SR, {other_name} | SR, {name} | change (points) | paired bootstrap p |",
        "|---|---|---|---|---|",
    ]
    for setting in SETTINGS:
        new = np.stack([per_seed[s][setting]["success"] for s in seeds])
        old = np.stack([other[s][setting]["success"] for s in seeds])
        changes = list(100 * (new.mean(axis=1) - old.mean(axis=1)))
        test = paired_bootstrap(new, old, resamples=2000, seed=0)
        lines.append(
            f"| {setting} | {100 * old.mean():.1f} | {100 * new.mean():.1f} | "
            f"{np.mean(changes):+.1f} ± {t_half_width(changes):.1f} | {test['p']:.3f} |"
        )
    return "\n".join(lines)


def test_seeds(
    args, folder: str, sound_dirs: dict[str, Path | None]
) -> dict[int, dict[str, dict[str, list[float]]]]:
    """Every seed's cell on every setting of ``sound_dirs`` (name → ``sound_dir``, ``None``: the
    bank's test sounds), each seed written to ``<results>/<benchmark>/<folder>/`` as
    ``<variant>-unheard-s<seed>.json``; with ``--reuse`` a seed already written is read back."""
    import torch

    torch.set_num_threads(1)
    root = Path(args.results) / args.benchmark / folder
    root.mkdir(parents=True, exist_ok=True)
    per_seed: dict[int, dict[str, dict[str, list[float]]]] = {}
    for seed in args.seeds:
        path = root / f"{args.variant}-unheard-s{seed}.json"
        if args.reuse and path.is_file():
            per_seed[seed] = read_reused(path, "settings", args.episodes)
            continue
        per_seed[seed] = {name: test_sounds(args, seed, d) for name, d in sound_dirs.items()}
        result = {"benchmark": args.benchmark, "variant": args.variant, "seed": seed}
        result["settings"] = per_seed[seed]
        path.write_text(json.dumps(result, separators=(",", ":")) + "\n")
        print(
            f"seed {seed}: "
            + ", ".join(f"{n} SR {np.mean(per_seed[seed][n]['success']):.3f}" for n in sound_dirs),
            flush=True,
        )
    return per_seed


def read_reused(path: Path, key: str, episodes: int) -> dict[str, dict[str, list]]:
    """A tested seed's per-episode columns per setting (``key`` of its JSON), read back for
    ``--reuse``; exits naming the file unless every setting holds ``episodes`` episodes."""
    columns = json.loads(path.read_text())[key]
    held = {len(c["success"]) for c in columns.values()}
    if held != {episodes}:
        raise SystemExit(f"{path} holds {sorted(held)} episodes, not --episodes {episodes}")
    return columns


def count(n: int, noun: str) -> str:
    """``n`` and ``noun``, plural unless one: ``1 seed``, ``3 seeds``."""
    return f"{n} {noun}" if n == 1 else f"{n} {noun}s"


def positive(text: str) -> int:
    """An ``--episodes`` count: an integer ≥ 1."""
    value = int(text)
    if value < 1:
        raise argparse.ArgumentTypeError(f"must be >= 1, got {value}")
    return value


def table(per_seed: dict[int, dict[str, dict[str, list[float]]]], episodes: int) -> str:
    """SR / SPL / SNA per setting (mean ± t interval over seeds, %) and the SR gap to the bank."""
    seeds = sorted(per_seed)
    lines = [
        f"{count(len(seeds), 'seed')} × {episodes} fixed test episodes per setting (same episodes and seeds)",
        "",
        "| test sounds | SR | SPL | SNA | SR gap to the bank (points) | paired bootstrap p |",
        "|---|---|---|---|---|---|",
    ]
    bank = np.stack([per_seed[s]["bank"]["success"] for s in seeds])
    for setting in SETTINGS:
        cells = []
        for metric in ("success", "spl", "sna"):
            values = [100 * float(np.mean(per_seed[s][setting][metric])) for s in seeds]
            cells.append(f"{np.mean(values):.1f} ± {t_half_width(values):.1f}")
        if setting == "bank":
            gap, p = "–", "–"
        else:
            other = np.stack([per_seed[s][setting]["success"] for s in seeds])
            gaps = 100 * (other.mean(axis=1) - bank.mean(axis=1))
            test = paired_bootstrap(other, bank, resamples=2000, seed=0)
            gap, p = f"{gaps.mean():+.1f} ± {t_half_width(list(gaps)):.1f}", f"{test['p']:.3f}"
        lines.append(f"| {setting} | " + " | ".join(cells) + f" | {gap} | {p} |")
    return "\n".join(lines)


def endings_table(per_seed: dict[int, dict[str, dict[str, list[float]]]]) -> str:
    """How the failed episodes ended, per setting, pooled over the seeds that kept
    ``learning.ENDING_COLUMNS`` ('' when none did): out of steps, or a STOP within each of
    :data:`STOP_DISTANCES_M` of the goal or beyond, as shares of the failures."""
    seeds = [
        s
        for s in sorted(per_seed)
        if all(set(learning.ENDING_COLUMNS) <= set(per_seed[s][n]) for n in SETTINGS)
    ]
    if not seeds:
        return ""
    near, far = STOP_DISTANCES_M
    heads = ("out of steps", f"STOP < {near:g} m", f"STOP {near:g}–{far:g} m", f"STOP > {far:g} m")
    lines = [
        f"How the failed episodes ended ({count(len(seeds), 'seed')} pooled; geodesic distances to the goal)",
        "",
        "| test sounds | failures | " + " | ".join(heads) + " | median STOP distance (m) |",
        "|---|---:|" + "---:|" * (len(heads) + 1),
    ]
    for setting in SETTINGS:
        columns = {
            k: np.concatenate([per_seed[s][setting][k] for s in seeds])
            for k in ("success", *learning.ENDING_COLUMNS)
        }
        failed = columns["success"] == 0
        distance, actions = columns["distance_to_goal"][failed], columns["num_actions"][failed]
        stopped = actions < learning.TEST_MAX_STEPS
        counts = (
            int((~stopped).sum()),
            int((stopped & (distance < near)).sum()),
            int((stopped & (distance >= near) & (distance <= far)).sum()),
            int((stopped & (distance > far)).sum()),
        )
        shares = [f"{100 * c / max(1, failed.sum()):.0f} %" for c in counts]
        median = f"{np.median(distance[stopped]):.1f}" if stopped.any() else "–"
        lines.append(f"| {setting} | {int(failed.sum())} | " + " | ".join(shares) + f" | {median} |")
    return "\n".join(lines)


if __name__ == "__main__":
    sys.exit(main())
