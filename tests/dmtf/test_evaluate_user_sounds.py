"""dmtf.evaluate on the user's own sounds (``sounds="files"``, ``env.sound_dir``): the oracle reaches
every goal."""

from __future__ import annotations

import json
from pathlib import Path

import pytest

from dmtf.evaluate import main as evaluate_main
from user_sounds import write_sound_dir

pytest.importorskip("avsim", reason="the avsim native module is not built (maturin develop)")


def test_dmtf_evaluates_on_the_user_sounds(tmp_path: Path) -> None:
    sound_dir = write_sound_dir(tmp_path / "sounds")
    out = tmp_path / "eval"
    sets = ["--set", f"env.sound_dir={sound_dir}", "--set", "env.width=36", "--set", "env.height=36"]
    argv = [
        "--agent",
        "oracle",
        *sets,
        "--splits",
        "val",
        "--sounds",
        "files",
        "--episodes",
        "2",
        "--plots",
        "0",
    ]
    assert evaluate_main([*argv, "--out", str(out)]) == 0
    result = json.loads((out / "report.json").read_text())["results"]["val/files"]
    assert result["success"]["mean"] == 1.0 and result["success"]["n"] == 2
