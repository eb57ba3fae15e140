"""``python -m avsim.export soundspaces`` and ``python -m avsim.export benchmark``.

``benchmark`` writes the benchmark scene sets (``docs/ARCHITECTURE.md``, "Benchmarks"): per benchmark
its homes (``homes.json``), the fixed val and test episodes of the heard and multiple sound settings
(``episodes/<split>_<sounds>.jsonl``, the ``dataset=`` format), their SHA-256 (``checksums.json``) and
the per-split statistics (``statistics.json``, also printed as a Markdown table).

``soundspaces``: procedural scenes written as SoundSpaces 1.0 data.

The output is SoundSpaces' ``data/`` folder (``binaural_rirs``, ``metadata``, ``datasets/audionav``,
``sounds/1s_all``, ``scene_datasets``) with ``--scenes`` scenes per split, the RIRs of each scene's
``--sources`` goals from every node and heading (44.1 kHz for replica, 16 kHz for mp3d), and
``--episodes`` episodes per scene in ``<split>_telephone`` and ``<split>_multiple``. SoundSpaces-based
code reads it as it reads the released data; avsim reads it back with
``preset="soundspaces-replica", data_root=OUT``.

Each goal costs ``nodes × 4`` RIR files, about 100–300 MB per goal for a Replica-sized home at
44.1 kHz; the sizes are printed as scenes are written.
"""

from __future__ import annotations

import argparse
import hashlib
import json
import sys
from pathlib import Path

from tqdm import tqdm

from avsim import _native
from avsim.viz.__main__ import _HelpWithDefaults, plain_text


def _parser() -> argparse.ArgumentParser:
    parser = argparse.ArgumentParser(
        prog="python -m avsim.export soundspaces",
        description=plain_text(__doc__),
        formatter_class=_HelpWithDefaults,
    )
    parser.add_argument("--preset", choices=("replica", "mp3d"), default="replica", help="scene family")
    parser.add_argument("--scenes", type=int, default=2, help="scenes per split")
    parser.add_argument("--splits", default="train,val,test", help="comma-separated splits to write")
    parser.add_argument("--episodes", type=int, default=20, help="episodes per scene")
    parser.add_argument("--sources", type=int, default=2, help="goals (sound-source nodes) per scene")
    parser.add_argument("--seed", type=int, default=0, help="seed of the episodes and sounds")
    parser.add_argument("--acoustic-quality", choices=("fast", "accurate"), default="fast")
    parser.add_argument(
        "--rir-floor-db",
        type=float,
        default=-80.0,
        help="cut each RIR after its last sample within this of its peak",
    )
    parser.add_argument("--out", type=Path, required=True, help="the data folder to write")
    return parser


def export_soundspaces(args: argparse.Namespace) -> Path:
    export = _native.SoundSpacesExport(
        args.out,
        preset=args.preset,
        scenes=args.scenes,
        episodes=args.episodes,
        sources=args.sources,
        seed=args.seed,
        acoustic_quality=args.acoustic_quality,
        rir_floor_db=args.rir_floor_db,
        splits=[s.strip() for s in args.splits.split(",") if s.strip()],
    )
    total_bytes = 0
    with tqdm(export.scenes(), desc="scenes", unit="scene") as bar:
        for split, index in bar:
            scene = export.export_scene(split, index)
            total_bytes += scene["rir_bytes"]
            bar.set_postfix_str(
                f"{split} {scene['name']}: {scene['nodes']} nodes, {total_bytes / 2**20:.0f} MiB RIRs"
            )
    return Path(export.finish())


BENCHMARK_SOUNDS = ("heard", "multiple")
"""The sound settings whose fixed episodes ``benchmark`` writes."""


def _benchmark_parser() -> argparse.ArgumentParser:
    parser = argparse.ArgumentParser(
        prog="python -m avsim.export benchmark",
        description="Writes the benchmarks' homes, fixed val/test episodes, checksums and statistics.",
        formatter_class=_HelpWithDefaults,
    )
    parser.add_argument("--benchmarks", default=",".join(_native.BENCHMARKS), help="comma-separated names")
    parser.add_argument(
        "--out", type=Path, required=True, help="folder to write one subfolder per benchmark to"
    )
    return parser


def statistics_table(name: str, statistics: list[dict]) -> str:
    """The per-split statistics of benchmark ``name`` as a Markdown table."""

    def quartiles(s: dict) -> str:
        return f"{s['mean']:.2f} ({s['q1']:.2f} / {s['median']:.2f} / {s['q3']:.2f})"

    rows = [
        f"| {name} {s['split']} | {s['homes']} | {s['nav_nodes']} | {s['mean_floor_area_m2']:.0f} "
        f"| {s['episodes']} | {quartiles(s['geodesic_m'])} | {quartiles(s['geodesic_to_euclidean'])} |"
        for s in statistics
    ]
    head = (
        "| split | homes | nav nodes | mean floor area m² | episodes | geodesic m: mean (q1 / median / q3) "
        "| geodesic / Euclidean: mean (q1 / median / q3) |\n|---|---|---|---|---|---|---|"
    )
    return "\n".join([head, *rows])


def export_benchmark(name: str, out: Path) -> dict[str, str]:
    """Writes benchmark ``name`` under ``out/name``; returns the episode files' SHA-256 by file name."""
    root = out / name
    (root / "episodes").mkdir(parents=True, exist_ok=True)
    (root / "homes.json").write_text(json.dumps(_native.benchmark_homes(name), indent=1) + "\n")
    statistics = _native.benchmark_statistics(name)
    (root / "statistics.json").write_text(json.dumps(statistics, indent=1) + "\n")
    checksums = {}
    for split in ("val", "test"):
        for sounds in BENCHMARK_SOUNDS:
            episodes = _native.replayed_episodes({"benchmark": name, "split": split, "sounds": sounds})
            text = "".join(json.dumps(e, separators=(",", ":")) + "\n" for e in episodes)
            file = f"{split}_{sounds}.jsonl"
            (root / "episodes" / file).write_text(text)
            checksums[file] = hashlib.sha256(text.encode()).hexdigest()
    (root / "checksums.json").write_text(json.dumps(checksums, indent=1) + "\n")
    print(statistics_table(name, statistics))
    return checksums


USAGE = "usage: python -m avsim.export {soundspaces,benchmark} --out DIR [options]   (--help for the options)"


def main(argv: list[str] | None = None) -> int:
    argv = sys.argv[1:] if argv is None else argv
    if argv and argv[0] == "benchmark":
        args = _benchmark_parser().parse_args(argv[1:])
        try:
            for name in [b.strip() for b in args.benchmarks.split(",") if b.strip()]:
                export_benchmark(name, args.out)
        except (ValueError, OSError, RuntimeError) as e:
            print(f"error: {e}", file=sys.stderr)
            return 1
        print(f"wrote the benchmarks to {args.out}")
        return 0
    if not argv or argv[0] != "soundspaces":
        print(USAGE, file=sys.stderr)
        return 0 if argv and argv[0] in ("-h", "--help") else 2
    args = _parser().parse_args(argv[1:])
    try:
        root = export_soundspaces(args)
    except (ValueError, OSError) as e:
        print(f"error: {e}", file=sys.stderr)
        return 1
    print(f"wrote SoundSpaces data to {root}")
    return 0


if __name__ == "__main__":
    sys.exit(main())
