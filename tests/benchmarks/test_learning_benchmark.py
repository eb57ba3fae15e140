"""``benchmarks/learning.py`` on the fake env: SoundSpaces' protocol per cell, and ``--reuse`` keeps
finished cells, so the grid can be filled over several runs."""

from __future__ import annotations

import importlib.util
import json
import subprocess
import sys
from pathlib import Path

import pytest
import scipy.stats
import torch

import dmtf_fakes

ROOT = Path(__file__).resolve().parents[2]
SETS = [
    "env.width=36",
    "env.height=36",
    "env.num_envs=2",
    "ppo.num_steps=8",
    "ppo.num_minibatches=1",
    "ppo.sequence_length=0",
    "model.d_model=32",
    "model.ff_dim=64",
    "model.hidden_size=64",
    "model.feature_size=64",
    "aids.goal_head_coef=0",
    "aids.curriculum=",
    f"env.id={dmtf_fakes.FAKE_ENV_ID}",
]


def _run(out: Path, *extra: str) -> subprocess.CompletedProcess:
    argv = [sys.executable, str(ROOT / "benchmarks" / "learning.py"), "--frames", "32", "--episodes", "2"]
    argv += ["--seeds", "0,1", "--variants", "av-nav", "--out", str(out), *extra]
    argv += [a for s in SETS for a in ("--set", s)]
    helpers = Path(dmtf_fakes.__file__).resolve().parent  # where the fake env's module is
    env = {"PYTHONPATH": str(helpers), "PATH": "/usr/bin:/bin"}
    return subprocess.run(argv, capture_output=True, text=True, timeout=600, cwd=helpers, env=env)


def test_cells_follow_the_protocol_and_reuse_keeps_finished_ones(tmp_path: Path) -> None:
    out = tmp_path / "grid"
    first = _run(out, "--reuse")
    assert first.returncode == 0, first.stderr[-2000:]
    heard = json.loads((out / "av-nav-heard-s0" / "test.json").read_text())
    unheard = json.loads((out / "av-nav-unheard-s0" / "test.json").read_text())
    assert sorted(heard) == ["test/heard", "train/heard"], "heard models: the heard sound only"
    assert sorted(unheard) == ["test/unheard"], "unheard models: unseen sounds in unseen scenes"
    for sounds, trained_with in (("heard", "heard"), ("unheard", "multiple")):
        ck = torch.load(out / f"av-nav-{sounds}-s1" / "checkpoint.pt", weights_only=True)
        assert ck["config"]["env"]["sounds"] == trained_with and ck["step"] >= 32
    tables = (out / "tables.md").read_text()
    assert "| AV-Nav (Concat) | 2 / 2 |" in tables and "| DMTF | 0 / 0 | – |" in tables, "cells not run"
    stamps = {p: p.stat().st_mtime_ns for p in out.glob("*/test.json")}
    assert len(stamps) == 8, "random and av-nav × heard, unheard × 2 seeds"
    again = _run(out, "--reuse")
    assert again.returncode == 0, again.stderr[-2000:]
    assert "trained av-nav" not in again.stdout, "finished cells are not trained again"
    assert {p: p.stat().st_mtime_ns for p in out.glob("*/test.json")} == stamps, "nor tested again"


def _learning_module():
    spec = importlib.util.spec_from_file_location("learning_benchmark", ROOT / "benchmarks" / "learning.py")
    module = importlib.util.module_from_spec(spec)
    spec.loader.exec_module(module)
    return module


def test_orderings_are_tested_with_welch_and_holm_adjusted() -> None:
    learning = _learning_module()
    # Holm by hand: sorted 0.01, 0.03, 0.04 → 3·0.01, 2·0.03, max(0.06, 1·0.04).
    assert learning.holm([0.04, 0.01, 0.03]) == pytest.approx([0.06, 0.03, 0.06])
    assert learning.holm([0.5, 0.9]) == pytest.approx([1.0, 1.0])

    def cell(sr: float) -> dict:
        return {"test/heard": {"success": {"mean": sr}}}

    results = {"dmtf": [cell(0.70), cell(0.72), cell(0.71)], "av-nav": [cell(0.50), cell(0.55), cell(0.52)]}
    lines = learning.comparisons(results)
    row = next(line for line in lines if line.startswith("| DMTF > AV-Nav (Concat) |"))
    welch = scipy.stats.ttest_ind([70, 72, 71], [50, 55, 52], equal_var=False).pvalue
    assert f"+18.7 (p {welch:.3f}," in row, row
    assert row.count("–") == 2, "seen scenes and unheard have no cells"
