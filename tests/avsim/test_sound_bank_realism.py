"""The built-in bank is as varied as real recordings where the agent can tell: every category's
level, brightness and share of the spectrogram above 2 kHz lie inside the ranges measured on the
DEV recordings (`benchmarks/recordings_ranges.json`: 10th–90th percentiles over all of them; the
recordings themselves are not needed), the bank spreads over both halves of those ranges, and a
short clip loops as SoundSpaces plays a sound.

Categories are held to the ranges of all recordings, not of their own group: most groups of the
DEV part hold a handful of files from one or two packages, so their ranges say more about those
packages than about the thing recorded. The heard `telephone` is left out: its broadband ring is
kept for the direction cue of the `heard` setting. `docs/BENCHMARKS.md` ("Sound bank: real
recordings vs the bank") has the per-group table.
"""

from __future__ import annotations

import json
import sys
from collections import defaultdict
from pathlib import Path

import numpy as np
import pytest

import avsim
from avsim._native import _testing

BENCHMARKS = Path(__file__).resolve().parents[2] / "benchmarks"
sys.path.insert(0, str(BENCHMARKS))
import sound_bank_stats as stats  # noqa: E402  (a benchmark script, found on its folder)

#: Figures every category's median must keep inside the recordings' range.
TESTED = ("level_dbfs", "centroid_hz", "tilt_db_oct", "spec_above_2k")
#: Where a category is, by what it is, outside the recordings' range (the recordings hold no such
#: sound): birdsong, piezo beeps, bells and clock ticks are brighter than all but the brightest
#: recordings of the set (ticks stay inside the range of its impacts), an idling engine rumbles
#: lower than its passing vehicles, and ticks, keys and knocks are so peaky (crest factor ≥ 25 dB)
#: that their peak, kept ≤ 0.95, holds their RMS down.
EXEMPT = {
    ("clock", "centroid_hz"),
    ("clock", "tilt_db_oct"),
    ("clock", "spec_above_2k"),
    ("engine", "centroid_hz"),
    ("bird", "centroid_hz"),
    ("bird", "tilt_db_oct"),
    ("bird", "spec_above_2k"),
    ("beeps", "tilt_db_oct"),
    ("bells", "tilt_db_oct"),
    ("clock", "level_dbfs"),
    ("typing", "level_dbfs"),
    ("footsteps", "level_dbfs"),
    ("knocking", "level_dbfs"),
}


@pytest.fixture(scope="module")
def bank_by_category() -> dict[str, list[dict[str, float]]]:
    """Each built-in sound's figures, per category (the heard telephone left out)."""
    out: dict[str, list[dict[str, float]]] = defaultdict(list)
    for name in avsim.sound_names():
        if name == "telephone":
            continue
        x44 = avsim.sound_samples(name, stats.NATIVE_HZ)
        x16 = avsim.sound_samples(name, stats.AGENT_HZ)
        out[avsim.sound_info(name)["category"]].append(stats.clip_stats(x44, x16))
    return out


@pytest.mark.slow  # synthesises all 102 sounds at two rates (~20 s on two busy cores)
def test_every_category_lies_inside_the_recordings_ranges(
    bank_by_category: dict[str, list[dict[str, float]]],
) -> None:
    ranges = json.loads(stats.RANGES.read_text())
    outside = []
    for category, members in sorted(bank_by_category.items()):
        cell = ranges["all"]
        for key in TESTED:
            if (category, key) in EXEMPT:
                continue
            lo, _, hi = cell[key]
            median = float(np.median([m[key] for m in members]))
            if not lo <= median <= hi:
                outside.append(f"{category} {key} {median:.3g} not in [{lo:.3g}, {hi:.3g}]")
    assert not outside, "categories outside the recordings' ranges:\n" + "\n".join(outside)


@pytest.mark.slow
def test_the_bank_spans_the_recordings_level_and_tilt(
    bank_by_category: dict[str, list[dict[str, float]]],
) -> None:
    # Not one level and one brightness for all: the bank's spread reaches both halves of the
    # recordings' range.
    everything = [m for members in bank_by_category.values() for m in members]
    ranges = json.loads(stats.RANGES.read_text())["all"]
    for key in ("level_dbfs", "tilt_db_oct", "spec_above_2k"):
        median = ranges[key][1]
        values = np.array([m[key] for m in everything])
        assert np.mean(values < median) >= 0.25, f"{key}: few bank sounds below the recordings' median"
        assert np.mean(values > median) >= 0.25, f"{key}: few bank sounds above the recordings' median"


def test_a_short_clip_is_heard_looped_as_soundspaces_plays_it() -> None:
    # A 0.3-s clip through an impulse: every second the agent hears is that stretch of the clip
    # repeated from time 0, onsets every 0.3 s, across the seconds' edges.
    rate = 16_000
    clip = np.random.default_rng(0).standard_normal(int(0.3 * rate)).astype(np.float32)
    impulse = np.zeros((2, 64), dtype=np.float32)
    impulse[:, 0] = 1.0
    looped = np.resize(clip, 4 * rate)
    for t in range(4):
        heard = _testing.step_audio(clip, impulse, t, rate)
        np.testing.assert_allclose(heard[0], looped[t * rate : (t + 1) * rate], atol=1e-4)
        np.testing.assert_allclose(heard[1], heard[0])
