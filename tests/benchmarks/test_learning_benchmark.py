"""``benchmarks/learning.py`` on the fake env: SoundSpaces' protocol per cell, and ``--reuse`` keeps
finished cells, so the grid can be filled over several runs."""

from __future__ import annotations

import argparse
import json
import subprocess
from pathlib import Path

import numpy as np
import pytest
import torch

from benchmark_scripts import FAKE_CELL_SETS, load, run_script

SETS = [*FAKE_CELL_SETS, "aids.goal_head_coef=0", "aids.curriculum="]


def _run(out: Path, *extra: str) -> subprocess.CompletedProcess:
    argv = ["--frames", "32", "--episodes", "4", "--seeds", "0,1", "--variants", "av-nav"]
    argv += ["--out", str(out / "runs"), "--results", str(out / "results"), *extra]
    return run_script("learning", argv, SETS)


def test_cells_follow_the_protocol_and_reuse_keeps_finished_ones(tmp_path: Path) -> None:
    first = _run(tmp_path, "--reuse")
    assert first.returncode == 0, first.stderr[-2000:]
    results = tmp_path / "results" / "replica"
    heard = json.loads((results / "av-nav-heard-s0" / "test.json").read_text())
    unheard = json.loads((results / "av-nav-unheard-s0" / "test.json").read_text())
    assert heard["setting"] == "test/heard" and unheard["setting"] == "test/unheard"
    assert len(heard["episodes"]["success"]) == 4, "per-episode results, in fixed-episode order"
    for sounds, trained_with in (("heard", "heard"), ("unheard", "multiple")):
        ck = torch.load(
            tmp_path / "runs" / "replica" / f"av-nav-{sounds}-s1" / "checkpoint.pt", weights_only=True
        )
        assert ck["config"]["env"]["sounds"] == trained_with and ck["step"] >= 32
        assert ck["config"]["env"]["benchmark"] == "replica"
    tables = (results / "tables.md").read_text()
    assert "| AV-Nav (Concat) | 2 / 2 |" in tables and "| DMTF | 0 / 0 | – |" in tables, "cells not run"
    stamps = {p: p.stat().st_mtime_ns for p in results.glob("*/test.json")}
    assert len(stamps) == 4, "av-nav × heard, unheard × 2 seeds"
    again = _run(tmp_path, "--reuse")
    assert again.returncode == 0, again.stderr[-2000:]
    assert "trained av-nav" not in again.stdout, "finished cells are not trained again"
    assert {p: p.stat().st_mtime_ns for p in results.glob("*/test.json")} == stamps, "nor tested again"
    other = _run(tmp_path, "--reuse", "--preset", "cpu-bench-aided")
    assert other.returncode != 0 and "'cpu-bench'" in other.stderr and "'cpu-bench-aided'" in other.stderr
    longer = run_script(
        "learning", ["--frames", "64", "--reuse", "--results", str(tmp_path / "results")], SETS
    )
    assert longer.returncode != 0 and "frames 32" in longer.stderr and "frames 64" in longer.stderr
    other_sets = run_script("learning", ["--frames", "32", "--results", str(tmp_path / "results")], SETS[:-1])
    assert other_sets.returncode != 0 and "aids.curriculum=" in other_sets.stderr, "nor two sets of overrides"
    assert {p: p.stat().st_mtime_ns for p in results.glob("*/test.json")} == stamps, "two grids never mix"
    rebuilt = _run(tmp_path, "--tables", "--preset", "cpu-bench-aided")
    assert rebuilt.returncode == 0, rebuilt.stderr[-2000:]
    header = "cells trained from preset `cpu-bench`, 32 frames per cell, with `"
    assert header in (results / "tables.md").read_text(), "the cells' own preset, frames and overrides"


def test_orderings_are_tested_paired_over_episodes_and_holm_adjusted(tmp_path: Path) -> None:
    learning = load("learning")
    rng = np.random.default_rng(0)
    draws = rng.random((3, 1000))

    def write(name: str, seed: int, success: np.ndarray) -> None:
        cell = tmp_path / f"{name}-s{seed}"
        cell.mkdir()
        episodes = {
            "success": success.tolist(),
            "spl": (0.5 * success).tolist(),
            "sna": (0.4 * success).tolist(),
        }
        (cell / "test.json").write_text(json.dumps({"episodes": episodes}))

    for seed in range(3):
        write("dmtf-heard", seed, (draws[seed] < 0.70).astype(float))
        write("av-nav-heard", seed, (draws[seed] < 0.50).astype(float))
        write("self-attention-heard", seed, (draws[seed] < 0.69).astype(float))
        write("random-goal-node", seed, (draws[seed] < 0.02).astype(float))
    cells = learning.collect(tmp_path)
    assert set(cells[("random", "unheard")]) == {0, 1, 2}, "a baseline fills both sound columns"
    aided = tmp_path / "aided"
    (aided / "dmtf-heard-s0").mkdir(parents=True)
    (aided / "dmtf-heard-s0" / "test.json").write_text((tmp_path / "dmtf-heard-s0" / "test.json").read_text())
    write("gan-unheard", 0, (draws[0] < 0.3).astype(float))
    beside = learning.collect(aided, baselines=tmp_path)
    assert set(beside) == {
        ("dmtf", "heard"),
        ("random", "heard"),
        ("random", "unheard"),
        ("gan", "unheard"),
    }, "from the baselines' folder: its baselines (a waypoint one per sound column), none of its cells"
    lines = learning.comparisons(cells)
    row = next(line for line in lines if line.startswith("| DMTF > AV-Nav (Concat) |"))
    gap = 100 * ((draws < 0.70).mean() - (draws < 0.50).mean())
    assert f"{gap:+.1f} (p 0.001," in row and "; 3 seeds): holds" in row, row
    close = next(line for line in lines if line.startswith("| DMTF > SA (self-attention) |"))
    assert "cannot tell" in close or "holds" in close, close
    table = learning.markdown(cells, "replica", rng.uniform(1, 30, 1000))
    assert "| Random | 3 / 3 |" in table and "by start–goal geodesic distance" in table


def test_av_wan_cells_train_from_its_own_preset_on_the_waypoint_env(tmp_path: Path) -> None:
    pytest.importorskip("avsim", reason="the avsim native module is not built (maturin develop)")
    learning = load("learning")
    args = argparse.Namespace(preset="cpu-bench", benchmark="replica", set=[], out=str(tmp_path), frames=0)
    cfg = learning.cell_config(args, "av-wan", "unheard", 1)
    assert cfg.env.id == "avsim/AudioGoalWaypoint-v0" and cfg.model.variant == "av-wan"
    assert cfg.env.kwargs["sounds"] == "multiple" and cfg.env.kwargs["distance_reward_scale"] == 0.25
    assert cfg.env.kwargs["benchmark"] == "replica" and cfg.env.kwargs["success_distance_m"] == 0.0
    assert cfg.train.total_steps == 250_880 and cfg.train.out.endswith("replica/av-wan-unheard-s1")
    assert learning.cell_preset("paper-replica", "unheard", "av-wan") == "paper-avwan-replica-unheard"
    assert learning.cell_preset("paper-mp3d", "heard", "av-wan") == "paper-avwan-mp3d"
    assert learning.cell_preset("cpu-bench", "heard", "dmtf") == "cpu-bench"
    assert learning.cell_preset("cpu-bench-aided", "heard", "av-wan") == "cpu-avwan-aided"
    args.preset = "cpu-default"  # no AV-WaN counterpart: refused before any cell trains
    with pytest.raises(SystemExit, match=r"av-wan trains on an env of its own.*'cpu-default'"):
        learning.cell_config(args, "av-wan", "heard", 0)


def test_learning_speed_tells_a_cell_that_learnt_late_from_one_that_never_did(tmp_path: Path) -> None:
    from types import SimpleNamespace

    from torch.utils.tensorboard import SummaryWriter

    learning = load("learning")
    args = SimpleNamespace(benchmark="replica", preset="cpu-bench", frames=0, set=[], out=str(tmp_path))
    results = tmp_path / "results"
    for seed, learns_at in ((0, 3000), (1, None)):
        tb = tmp_path / f"tb{seed}"
        writer = SummaryWriter(str(tb))
        for step in range(0, 5000, 250):
            learnt = learns_at is not None and step >= learns_at
            writer.add_scalar("metrics/success", 0.9 if learnt or step == 250 else 0.1, step)
            window = 100 if step >= 500 else 50  # the 0.9 at 250 is half a window's: not learnt
            writer.add_scalar("metrics/window_episodes", window, step)
        writer.close()
        cell = results / learning.cell_name("dmtf", "heard", seed)
        cell.mkdir(parents=True)
        cfg = learning.cell_config(args, "dmtf", "heard", seed)
        curve = learning.write_curve(cfg, cell / learning.CURVE_FILE, tb)
        assert curve["frames"][0] == 500 and len(curve["frames"]) == 18
        assert curve["first_crossing"] == learns_at
    table = "\n".join(learning.learning_speed(results))
    total = f"{learning.C.CPU_BENCH_FRAMES:,}"
    assert f"| DMTF | heard | 0, 1 | 3,000 / not in {total} | 0.90 / 0.10 |" in table
    assert learning.learning_speed(tmp_path / "empty") == []
