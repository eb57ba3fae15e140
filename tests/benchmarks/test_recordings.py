"""``benchmarks/recordings.py``: the curated recordings' manifest is complete and its DEV / HELD-OUT
split is the deterministic one; an installed set (skipped when absent) holds what it lists."""

from __future__ import annotations

import importlib.util
import sys
import types
import wave
from pathlib import Path

import pytest

BENCHMARKS = Path(__file__).resolve().parents[2] / "benchmarks"


def _recordings() -> types.ModuleType:
    spec = importlib.util.spec_from_file_location("recordings", BENCHMARKS / "recordings.py")
    assert spec is not None and spec.loader is not None
    module = importlib.util.module_from_spec(spec)
    sys.modules.setdefault("recordings", module)
    spec.loader.exec_module(module)
    return module


recordings = _recordings()


def test_every_source_has_a_licence_a_group_and_a_unique_name() -> None:
    rows = recordings.load_manifest(Path("/nonexistent"))  # the repository's manifest
    assert [r["file"] for r in rows] == [recordings.sound_id(s) + ".wav" for s in recordings.SOURCES]
    assert len({r["file"] for r in rows}) == len(rows)
    for row in rows:
        assert row["licence"] and row["licence"] != "unstated", row
        assert row["group"] in recordings.GROUPS, row
        assert row["category"] in recordings.GROUPS[row["group"]], row
        assert row["native_rate_hz"] >= 16_000, row
        assert row["length"] == recordings.length_group(row["duration_s"]), row


def test_the_split_is_the_deterministic_alternation_and_covers_both_parts() -> None:
    rows = recordings.load_manifest(Path("/nonexistent"))
    again = [{k: r[k] for k in ("file", "group", "length")} for r in rows]
    recordings.assign_parts(again)
    assert [r["part"] for r in again] == [r["part"] for r in rows]
    for part in ("dev", "held_out"):
        for length in ("short", "long"):
            assert sum(r["part"] == part and r["length"] == length for r in rows) >= 15, (part, length)


def test_an_installed_set_holds_the_manifest_files_at_44k_mono() -> None:
    root = recordings.DEFAULT_ROOT
    if not recordings.installed(root):
        pytest.skip(f"no recordings installed under {root} (python benchmarks/recordings.py install)")
    for row in recordings.load_manifest(root):
        path = root / str(row["part"]) / "test" / str(row["file"])
        with wave.open(str(path)) as w:
            assert (w.getframerate(), w.getnchannels()) == (recordings.RATE_HZ, 1), path
            assert abs(w.getnframes() / w.getframerate() - float(row["duration_s"])) < 1e-3, path
        if row["length"] != "mid":
            assert (root / f"{row['part']}_{row['length']}" / "test" / str(row["file"])).is_file()
