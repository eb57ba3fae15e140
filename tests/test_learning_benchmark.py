"""``benchmarks/learning.py`` on the fake env: SoundSpaces' protocol per cell, and ``--reuse`` keeps
finished cells, so the grid can be filled over several runs."""

from __future__ import annotations

import json
import subprocess
import sys
from pathlib import Path

import torch

import dmtf_fakes

ROOT = Path(__file__).resolve().parents[1]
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
    env = {"PYTHONPATH": str(ROOT / "tests"), "PATH": "/usr/bin:/bin"}
    return subprocess.run(argv, capture_output=True, text=True, timeout=600, cwd=ROOT / "tests", env=env)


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
