"""Which recordings an unheard agent fails on: its success per group and kind of recording, on the
DEV part (the part one may look at; the HELD-OUT part stays for ``recordings_gap.py``).

The unheard cells of ``benchmarks/learning.py`` are tested on the first ``--episodes`` fixed test
episodes of the unseen test homes with the DEV short clips (``dev_short``) and the DEV longer
recordings (``dev_long``), the sound of each episode read from the replayed episodes. Per length,
group (``benchmarks/recordings_manifest.json``: phones, alarms, speech, music, ...) and kind
(``recorded`` by a microphone, or ``designed``: desktop-theme event sounds), the successes pooled
over seeds. Results go to ``<results>/<benchmark>/recordings_groups/<variant>-unheard-s<seed>.json``
(per-episode sound and success).

    python benchmarks/recordings_groups.py --preset cpu-bench-aided --results docs/results/aided-coloured \\
        --out runs/aided-coloured --seeds 0,1,2 --episodes 200 --reuse \\
        --set train.augment_level_db=10 --set train.augment_tilt_db_per_octave=3
"""

from __future__ import annotations

import json
import sys
from collections import defaultdict
from pathlib import Path

sys.path.insert(0, str(Path(__file__).resolve().parent))
import learning
import recordings
import recordings_gap

DEV = {"short": "dev_short", "long": "dev_long"}
"""The DEV part's folders per length, under the install root."""


def test_seed(args, seed: int) -> dict[str, dict[str, list]]:
    """Per length: the sound and the success of each of the first ``args.episodes`` episodes."""
    import avsim
    from dmtf.envs import env_kwargs
    from dmtf.trainer import CHECKPOINT_NAME

    out = {}
    for length, folder in DEV.items():
        cfg = recordings_gap.files_config(args, seed, Path(args.recordings) / folder)
        episodes = avsim.replayed_episodes(env_kwargs(cfg, split="test"))[: args.episodes]
        tested = learning.test_checkpoint(
            cfg, Path(cfg.train.out) / CHECKPOINT_NAME, episodes=args.episodes, seed=seed + 1000
        )
        out[length] = {"sound": [e["sound"] for e in episodes], "success": tested["episodes"]["success"]}
    return out


def table(per_seed: dict[int, dict[str, dict[str, list]]], manifest: list[dict]) -> str:
    """Successes / episodes and SR per (length, group, kind), pooled over seeds, worst first."""
    info = {Path(str(r["file"])).stem: r for r in manifest}
    counts: dict[tuple[str, str, str], list[float]] = defaultdict(list)
    for result in per_seed.values():
        for length, columns in result.items():
            for sound, success in zip(columns["sound"], columns["success"], strict=True):
                r = info.get(sound, {})
                counts[(length, str(r.get("group", "?")), str(r.get("kind", "?")))].append(success)
    lines = [
        f"{len(per_seed)} seeds × the first episodes with the DEV recordings, pooled",
        "",
        "| length | group | kind | successes / episodes | SR |",
        "|---|---|---|---:|---:|",
    ]
    for (length, group, kind), v in sorted(
        counts.items(), key=lambda kv: (kv[0][0], sum(kv[1]) / len(kv[1]))
    ):
        lines.append(
            f"| {length} | {group} | {kind} | {sum(v):.0f} / {len(v)} | {100 * sum(v) / len(v):.0f} % |"
        )
    return "\n".join(lines)


def main(argv: list[str] | None = None) -> int:
    ap = recordings_gap.parser(__doc__)
    ap.set_defaults(episodes=200)
    args = ap.parse_args(argv)
    root = Path(args.recordings)
    if not recordings.installed(root):
        ap.error(f"no recordings under {root}: run `python benchmarks/recordings.py install`")
    import torch

    torch.set_num_threads(1)  # as recordings_gap.py: the env's threads need the cores
    folder = Path(args.results) / args.benchmark / "recordings_groups"
    folder.mkdir(parents=True, exist_ok=True)
    per_seed = {}
    for seed in args.seeds:
        path = folder / f"{args.variant}-unheard-s{seed}.json"
        if args.reuse and path.is_file():
            per_seed[seed] = recordings_gap.read_reused(path, "lengths", args.episodes)
            continue
        per_seed[seed] = test_seed(args, seed)
        result = {
            "benchmark": args.benchmark,
            "variant": args.variant,
            "seed": seed,
            "lengths": per_seed[seed],
        }
        path.write_text(json.dumps(result, separators=(",", ":")) + "\n")
    print(table(per_seed, recordings.load_manifest(root)))
    return 0


if __name__ == "__main__":
    sys.exit(main())
