"""The benchmark scene sets through Python: homes, fixed episodes matching their committed checksums,
splits matched in difficulty, envs that replay them."""

from __future__ import annotations

import json
from pathlib import Path

import gymnasium
import pytest

from avsim import _native
from avsim.export import main as export_main

RESULTS = Path(__file__).resolve().parents[2] / "docs" / "results" / "benchmarks"
SPLIT_SIZES = {"replica": (9, 4, 5), "mp3d": (59, 11, 15)}


@pytest.mark.parametrize("name", sorted(SPLIT_SIZES))
def test_homes_split_as_soundspaces_splits_its_datasets(name: str) -> None:
    homes = _native.benchmark_homes(name)
    sizes = tuple(len(homes[s]) for s in ("train", "val", "test"))
    assert sizes == SPLIT_SIZES[name]
    names = [h["name"] for split in homes.values() for h in split]
    assert len(set(names)) == len(names), "a home in two splits"
    assert homes == _native.benchmark_homes(name), "derived the same way every time"


@pytest.mark.parametrize("name", sorted(SPLIT_SIZES))
def test_val_and_test_episodes_are_as_long_as_train_ones(name: str) -> None:
    stats = {s["split"]: s for s in _native.benchmark_statistics(name)}
    train = stats["train"]["geodesic_m"]["mean"]
    for split in ("val", "test"):
        assert stats[split]["episodes"] == _native.TEST_EPISODE_COUNT
        assert abs(stats[split]["geodesic_m"]["mean"] - train) / train < 0.10, (split, stats[split], train)


def test_the_export_writes_the_committed_episodes(tmp_path: Path) -> None:
    assert export_main(["benchmark", "--out", str(tmp_path)]) == 0
    for name in SPLIT_SIZES:
        written = json.loads((tmp_path / name / "checksums.json").read_text())
        committed = json.loads((RESULTS / name / "checksums.json").read_text())
        assert written == committed, f"{name}: the fixed episodes changed; rerun the export and say why"
        lines = (tmp_path / name / "episodes" / "test_heard.jsonl").read_text().splitlines()
        assert len(lines) == _native.TEST_EPISODE_COUNT
        assert json.loads((RESULTS / name / "homes.json").read_text()) == _native.benchmark_homes(name)


def test_an_env_on_a_benchmark_split_replays_its_fixed_episodes() -> None:
    kwargs = {"benchmark": "replica", "split": "test", "sounds": "heard"}
    fixed = _native.replayed_episodes(kwargs)
    assert len(fixed) == _native.TEST_EPISODE_COUNT
    env = gymnasium.make_vec(
        "avsim/AudioPointGoal-v0", num_envs=4, vectorization_mode="vector_entry_point", sensors=[], **kwargs
    )
    env.reset(seed=0)
    # Round robin: env i starts with fixed episode i.
    assert [e["start_node"] for e in env.episodes()] == [e["start_node"] for e in fixed[:4]]
    env.close()
    assert _native.replayed_episodes({"benchmark": "replica", "split": "train"}) is None
