"""``python -m dmtf.train``: train an audio-visual navigation policy on avsim.

Until the learner lands this builds a procedural scene and prints a summary, so the README's
quick-start command is already the final one.
"""

from __future__ import annotations

import argparse

import avsim


def main(argv: list[str] | None = None) -> None:
    parser = argparse.ArgumentParser(prog="python -m dmtf.train", description=__doc__)
    parser.add_argument("--seed", type=int, default=0, help="scene and training seed")
    args = parser.parse_args(argv)
    scene = avsim.Scene.shoebox((4.0, 3.0, 5.0), [0.2])
    print(f"avsim {avsim.__version__}: {scene!r} (seed {args.seed}); the learner is not built yet.")


if __name__ == "__main__":
    main()
