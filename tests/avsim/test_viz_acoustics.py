"""``python -m avsim.viz acoustics`` writes listenable WAVs and readable pictures."""

from __future__ import annotations

import wave
from pathlib import Path

import numpy as np

from viz_cli import run_viz


def _rms(path: Path) -> float:
    with wave.open(str(path)) as f:
        assert f.getnchannels() == 2 and f.getsampwidth() == 2 and f.getframerate() == 16000
        pcm = np.frombuffer(f.readframes(f.getnframes()), "<i2").astype(np.float64)
    return float(np.sqrt(np.mean(pcm**2)))


def test_viz_acoustics_writes_wavs_whose_levels_follow_the_geometry(tmp_path: Path) -> None:
    run_viz("acoustics", "--seed", "0", "--seconds", "2", "--out", str(tmp_path))
    for name in ("rirs.png", "drr_map.png"):
        assert (tmp_path / name).read_bytes()[:8] == b"\x89PNG\r\n\x1a\n"
    level = {p.stem.removeprefix("telephone_"): _rms(p) for p in tmp_path.glob("telephone_*.wav")}
    assert {"near", "far"} <= set(level), level
    assert level["near"] > 1.5 * level["far"], level
    if {"behind_wall", "through_door"} <= set(level):
        assert level["through_door"] > level["behind_wall"], level
