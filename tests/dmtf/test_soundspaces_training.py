"""dmtf trains and evaluates on a SoundSpaces data folder (``tests/helpers/soundspaces_fixture.py``)
read by the real env."""

from __future__ import annotations

import json
from pathlib import Path

import pytest

import soundspaces_fixture as ss
from dmtf.evaluate import main as evaluate_main
from dmtf.train import main as train_main

pytest.importorskip("avsim", reason="the avsim native module is not built (maturin develop)")


def test_dmtf_trains_and_evaluates_on_soundspaces_data(tmp_path: Path) -> None:
    data = ss.build(tmp_path / "data", splits=("train", "val"))
    sets = [
        "env.benchmark=",  # SoundSpaces' data brings its own scenes and episodes
        "env.preset=soundspaces-replica",
        f"env.data_root={data.root}",
        "env.sample_rate=44100",
        "env.width=36",
        "env.height=36",
        "env.num_envs=2",
        "model.d_model=32",
        "model.ff_dim=64",
        "model.hidden_size=64",
        "model.feature_size=64",
        "ppo.num_steps=8",
        "ppo.num_minibatches=1",
        "ppo.sequence_length=0",
        "train.eval_episodes=0",
        "train.progress=false",
        "train.torch_threads=1",
    ]
    args = [a for s in sets for a in ("--set", s)]
    run = tmp_path / "run"
    assert train_main([*args, "--out", str(run), "--total-steps", "32"]) == 0
    out = tmp_path / "eval"
    checkpoint = run / "checkpoint.pt"
    assert (
        evaluate_main(
            ["--checkpoint", str(checkpoint), "--splits", "val", "--episodes", "2", "--out", str(out)]
        )
        == 0
    )
    report = json.loads((out / "report.json").read_text())
    assert set(report["results"]) == {"val/heard"} and report["results"]["val/heard"]["success"]["n"] == 2
