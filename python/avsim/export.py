"""``python -m avsim.export soundspaces``: procedural scenes written as SoundSpaces 1.0 data.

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


def main(argv: list[str] | None = None) -> int:
    argv = sys.argv[1:] if argv is None else argv
    if not argv or argv[0] != "soundspaces":
        print(
            "usage: python -m avsim.export soundspaces --out DIR [options]   (--help for the options)",
            file=sys.stderr,
        )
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
