"""``benchmarks/recordings_gap.py --against``: the SR change of one set of cells against another's on
the same episodes, per setting, with the paired test."""

from __future__ import annotations

import json

import numpy as np
import pytest

from benchmark_scripts import load

gap = load("recordings_gap")


def _cells(rates: dict[str, float], seed: int) -> dict[str, dict[str, list[float]]]:
    """A seed's per-episode successes (100 episodes) at the given SR per setting."""
    rng = np.random.default_rng(seed)
    out = {}
    for setting, rate in rates.items():
        success = np.zeros(100)
        success[rng.permutation(100)[: round(100 * rate)]] = 1
        out[setting] = {"success": success.tolist()}
    return out


def test_the_change_table_reports_each_settings_change_in_points_and_its_test() -> None:
    before = {s: _cells({"bank": 0.6, "short": 0.5, "long": 0.4}, s) for s in range(3)}
    after = {s: _cells({"bank": 0.6, "short": 0.5, "long": 0.7}, s + 10) for s in range(3)}
    rows = {
        line.split(" | ")[0].strip("| "): line.split(" | ")
        for line in gap.change_table(after, before, "new", "old").splitlines()
        if line.startswith("| ") and not line.startswith("| test")
    }
    assert set(rows) == set(gap.SETTINGS)
    assert rows["long"][1:4] == ["40.0", "70.0", "+30.0 ± 0.0"]
    assert float(rows["long"][4].strip(" |")) < 0.01, "30 points on 300 paired episodes"
    assert rows["bank"][3] == "+0.0 ± 0.0" and float(rows["bank"][4].strip(" |")) > 0.5


def test_the_groups_table_pools_seeds_per_length_group_and_kind_worst_first() -> None:
    groups = load("recordings_groups")
    manifest = [
        {"file": "phone.wav", "group": "phones", "kind": "designed"},
        {"file": "dog.wav", "group": "animals", "kind": "recorded"},
    ]
    per_seed = {
        0: {"short": {"sound": ["phone", "dog", "dog"], "success": [0.0, 1.0, 1.0]}},
        1: {"short": {"sound": ["phone", "dog"], "success": [1.0, 0.0]}},
    }
    rows = [line for line in groups.table(per_seed, manifest).splitlines() if line.startswith("| short")]
    assert rows == [
        "| short | phones | designed | 1 / 2 | 50 % |",
        "| short | animals | recorded | 2 / 3 | 67 % |",
    ]


def test_a_longer_test_has_a_folder_of_its_own_and_a_reused_seed_must_hold_its_count(tmp_path) -> None:
    assert gap.results_folder("recordings", gap.EPISODES) == "recordings"
    assert gap.results_folder("recordings", 1000) == "recordings-1000"
    folder = tmp_path / "replica" / "recordings"
    folder.mkdir(parents=True)
    held = {s: {"success": [1.0] * 100} for s in gap.SETTINGS}
    (folder / "dmtf-unheard-s0.json").write_text(json.dumps({"settings": held}))
    args = gap.parser("").parse_args(["--results", str(tmp_path), "--seeds", "0", "--reuse"])
    assert gap.test_seeds(args, "recordings", {})[0] == held
    args.episodes = 200
    with pytest.raises(SystemExit, match=r"holds \[100\] episodes, not --episodes 200"):
        gap.test_seeds(args, "recordings", {})


def test_the_endings_table_sorts_each_settings_failures_by_where_they_stopped() -> None:
    limit = gap.learning.TEST_MAX_STEPS
    # Per setting: one success, then failures out of steps, stopped 0.5 m, 2 m and 9 m away.
    episodes = {
        "success": [1.0, 0.0, 0.0, 0.0, 0.0],
        "distance_to_goal": [0.0, 4.0, 0.5, 2.0, 9.0],
        "num_actions": [40.0, float(limit), 30.0, 60.0, 12.0],
    }
    per_seed = {0: {s: episodes for s in gap.SETTINGS}, 1: {s: episodes for s in gap.SETTINGS}}
    rows = [line for line in gap.endings_table(per_seed).splitlines() if line.startswith("| bank")]
    assert rows == ["| bank | 8 | 25 % | 25 % | 25 % | 25 % | 2.0 |"]
    # A seed written before the ending columns were kept is left out, not read as zeros.
    per_seed[2] = {s: {"success": [0.0] * 5} for s in gap.SETTINGS}
    assert "| bank | 8 |" in gap.endings_table(per_seed)
    assert gap.endings_table({2: per_seed[2]}) == ""
