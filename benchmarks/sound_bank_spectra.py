"""Spectral content of the built-in sound bank, per category.

For every built-in sound: the spectral centroid (Hz, power-weighted mean frequency of the whole
loop) and the share of its energy above 2 kHz, at the native 44.1 kHz and at the agent's 16 kHz
(where everything above 8 kHz is gone); the share below 500 Hz; and the level of its quietest 1-s
window relative to the whole loop (dB, windows starting every 50 ms around the loop, as the agent
hears second t of the looped sound). Categories report the mean over their variants; the heard
`telephone` (variant 0) gets a row of its own.

    python benchmarks/sound_bank_spectra.py                    # markdown table on stdout
    python benchmarks/sound_bank_spectra.py --save after.json  # also keep the per-sound numbers
    python benchmarks/sound_bank_spectra.py --before before.json   # before → after columns

The bank is synthesised from fixed seeds, so every run prints the same table (about 10 s).
"""

from __future__ import annotations

import argparse
import json
from collections import defaultdict
from pathlib import Path

import numpy as np

import avsim

#: Sample rates analysed, Hz: the bank's native rate and the agent's default rate.
RATES_HZ = (44_100, 16_000)
#: Frequency splitting "high" from "low" energy, Hz (a head casts a shadow above ~1.5 kHz).
HIGH_HZ = 2_000.0
#: Frequency below which energy counts as "low", Hz.
LOW_HZ = 500.0
#: Step between the starts of the 1-s windows checked for silence, seconds.
WINDOW_STEP_S = 0.05


def spectrum_stats(samples: np.ndarray, sample_rate_hz: int) -> dict[str, float]:
    """Centroid (Hz) and energy shares above HIGH_HZ and below LOW_HZ of one whole loop."""
    power = np.abs(np.fft.rfft(samples.astype(np.float64))) ** 2
    freqs = np.fft.rfftfreq(len(samples), 1.0 / sample_rate_hz)
    power[0] = 0.0  # the mean carries no sound
    total = float(power.sum())
    return {
        "centroid_hz": float((freqs * power).sum() / total),
        "above_2k": float(power[freqs >= HIGH_HZ].sum() / total),
        "below_500": float(power[freqs < LOW_HZ].sum() / total),
    }


def quietest_second_db(samples: np.ndarray, sample_rate_hz: int) -> float:
    """Level of the quietest 1-s window of the looped sound relative to the loop's RMS, dB."""
    x = samples.astype(np.float64)
    looped = np.concatenate([x] * (sample_rate_hz // len(x) + 2))
    energy = np.concatenate([[0.0], np.cumsum(looped**2)])
    starts = np.arange(0, len(x), max(1, int(WINDOW_STEP_S * sample_rate_hz)))
    window = energy[starts + sample_rate_hz] - energy[starts]
    mean_square = float(np.mean(x**2))
    return float(10.0 * np.log10(max(window.min() / sample_rate_hz, 1e-20) / mean_square))


def sound_stats(name: str) -> dict[str, float]:
    """Every figure of one sound (keys suffixed with the rate in kHz where it matters)."""
    out: dict[str, float] = {}
    for rate in RATES_HZ:
        samples = avsim.sound_samples(name, rate)
        tag = f"{rate // 1000}k"
        out.update({f"{key}_{tag}": value for key, value in spectrum_stats(samples, rate).items()})
    out["quietest_s_db"] = quietest_second_db(avsim.sound_samples(name, 16_000), 16_000)
    return out


def bank_stats() -> dict[str, dict[str, float | str]]:
    """Per-sound figures with each sound's category, for the whole built-in bank."""
    return {
        name: {"category": avsim.sound_info(name)["category"], **sound_stats(name)}
        for name in avsim.sound_names()
    }


def grouped(stats: dict[str, dict[str, float | str]]) -> dict[str, dict[str, float]]:
    """Mean figures per category, plus a `telephone (heard)` row for the heard sound alone."""
    groups: dict[str, list[dict[str, float | str]]] = defaultdict(list)
    for s in stats.values():
        groups[str(s["category"])].append(s)
    rows: dict[str, dict[str, float]] = {}
    if "telephone" in stats:
        rows["telephone (heard)"] = {k: float(v) for k, v in stats["telephone"].items() if k != "category"}
    for category, members in groups.items():
        keys = [k for k in members[0] if k != "category"]
        rows[category] = {k: float(np.mean([float(m[k]) for m in members])) for k in keys}
    return rows


def mostly_low_share(stats: dict[str, dict[str, float | str]]) -> float:
    """Share of the bank's sounds with more than half their energy below LOW_HZ (44.1 kHz)."""
    return float(np.mean([float(s["below_500_44k"]) > 0.5 for s in stats.values()]))


def table(after: dict[str, dict[str, float | str]], before: dict[str, dict[str, float | str]] | None) -> str:
    """The markdown table: one row per category, before → after where `before` is given."""
    rows_after = grouped(after)
    rows_before = grouped(before) if before is not None else {}

    def cell(category: str, key: str, fmt: str) -> str:
        new = format(rows_after[category][key], fmt)
        old = rows_before.get(category, {}).get(key)
        return new if old is None else f"{format(old, fmt)} → {new}"

    header = (
        "| category | centroid 44.1 kHz (Hz) | > 2 kHz, 44.1 kHz | centroid 16 kHz (Hz) | > 2 kHz, 16 kHz "
        "| < 500 Hz, 44.1 kHz | quietest 1-s window (dB) |"
    )
    lines = [header, "|---|---:|---:|---:|---:|---:|---:|"]
    columns = [
        ("centroid_hz_44k", ".0f"),
        ("above_2k_44k", ".0%"),
        ("centroid_hz_16k", ".0f"),
        ("above_2k_16k", ".0%"),
        ("below_500_44k", ".0%"),
        ("quietest_s_db", ".1f"),
    ]
    for category in rows_after:
        lines.append(f"| {category} | " + " | ".join(cell(category, key, fmt) for key, fmt in columns) + " |")
    share = f"{mostly_low_share(after):.0%}"
    if before is not None:
        share = f"{mostly_low_share(before):.0%} → {share}"
    lines.append("")
    lines.append(f"Sounds with more than half their energy below 500 Hz: {share} of {len(after)}.")
    return "\n".join(lines)


def main() -> None:
    parser = argparse.ArgumentParser(
        description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter
    )
    parser.add_argument("--save", type=Path, help="write the per-sound figures to this JSON file")
    parser.add_argument("--before", type=Path, help="per-sound figures (from --save) to show as 'before'")
    args = parser.parse_args()
    after = bank_stats()
    if args.save is not None:
        args.save.write_text(json.dumps(after, indent=1, sort_keys=True))
    before = json.loads(args.before.read_text()) if args.before is not None else None
    print(table(after, before))


if __name__ == "__main__":
    main()
