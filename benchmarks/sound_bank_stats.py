"""Real recordings vs the built-in sound bank, per group of categories: what an agent hears.

For every sound, as the env plays it (looped from time 0; `docs/ARCHITECTURE.md`, "SoundSpaces
data", and `audio::convolve`): the spectral centroid, spread (bandwidth) and tilt (dB per octave,
a line through the octave-band levels 125 Hz – 16 kHz), at 44.1 kHz; onsets per second and the
share of silent 10-ms frames in the one-second windows of the looped clip; the crest factor and
the level (RMS, dBFS) of the clip; its length; and the statistics of the spectrogram the policy
sees at 16 kHz (`avsim.spectrogram` of the dry looped second, both ears alike): its mean and
standard deviation, the share of near-zero bins and the share of its sum above 2 kHz, where the
head casts the level differences that carry the side. Recordings are read as `sounds="files"`
reads them (`avsim.load_wav`, no normalisation); built-in sounds with `avsim.sound_samples`.

    python benchmarks/recordings.py install               # once: the recordings (DEV part used)
    python benchmarks/sound_bank_stats.py                 # markdown tables on stdout
    python benchmarks/sound_bank_stats.py --plot docs/img/sound_bank_vs_recordings.png \\
        --save stats.json                                  # also the plot and the per-sound figures

Only the DEV part of the recordings is read (`--part held_out` exists for the final check, not for
tuning). The bank is synthesised from fixed seeds and the recordings are fixed files, so every
run prints the same tables.
"""

from __future__ import annotations

import argparse
import json
from pathlib import Path

import numpy as np

import avsim
from recordings import DEFAULT_ROOT, GROUPS, installed, load_manifest
from sound_bank_spectra import HIGH_HZ, spectrum_stats

#: Rate of the spectral figures (SoundSpaces' and the recordings' rate), Hz.
NATIVE_HZ = 44_100
#: Rate of the spectrogram figures (the agent's default), Hz.
AGENT_HZ = 16_000
#: Frame of the level envelope (onsets, silence), seconds.
FRAME_S = 0.01
#: A frame this far below the looped clip's RMS is silent, dB.
SILENCE_DB = -30.0
#: An onset: the frame level rises this much above the minimum of the previous ONSET_LOOKBACK
#: frames, dB, at least ONSET_GAP_S after the previous onset.
ONSET_RISE_DB = 9.0
ONSET_LOOKBACK = 5
ONSET_GAP_S = 0.05
#: Seconds of the looped clip analysed for onsets and silence (at least the clip and one loop).
LOOPED_S = 4
#: A spectrogram bin is near zero below this value (log1p of a pooled magnitude).
NEAR_ZERO = 0.01
#: Octave-band centres of the tilt fit, Hz.
OCTAVES_HZ = 125.0 * 2.0 ** np.arange(8)

#: The recordings' ranges kept in the repository (`--ranges`), for the bank's tests.
RANGES = Path(__file__).with_name("recordings_ranges.json")
#: Fewest recordings of a group for it to get ranges of its own.
MIN_GROUP = 8

#: Figures in table order: key, column title, format.
COLUMNS = (
    ("duration_s", "length (s)", ".2f"),
    ("level_dbfs", "level (dBFS)", ".1f"),
    ("crest_db", "crest (dB)", ".1f"),
    ("centroid_hz", "centroid (Hz)", ".0f"),
    ("bandwidth_hz", "bandwidth (Hz)", ".0f"),
    ("tilt_db_oct", "tilt (dB/oct)", ".1f"),
    ("onsets_per_s", "onsets /s", ".1f"),
    ("silent_share", "silent 10 ms", ".0%"),
    ("spec_mean", "spec. mean", ".3f"),
    ("spec_std", "spec. std", ".3f"),
    ("spec_near_zero", "spec. ≈ 0", ".0%"),
    ("spec_above_2k", "spec. > 2 kHz", ".0%"),
)


def looped(x: np.ndarray, n: int) -> np.ndarray:
    """The first `n` samples of `x` looped from time 0, as the env plays a source."""
    return np.resize(x, n)


def frame_levels_db(x: np.ndarray, rate: int) -> np.ndarray:
    """RMS of consecutive FRAME_S frames, dB relative to the RMS of the whole of `x`."""
    frame = int(FRAME_S * rate)
    frames = x[: len(x) // frame * frame].reshape(-1, frame)
    rms = np.sqrt(np.mean(frames**2, axis=1))
    return 20.0 * np.log10(np.maximum(rms, 1e-10) / max(float(np.sqrt(np.mean(x**2))), 1e-10))


def onsets_per_s(levels_db: np.ndarray) -> float:
    """Onsets per second in a frame-level envelope (rise of ONSET_RISE_DB over the recent minimum)."""
    gap = round(ONSET_GAP_S / FRAME_S)
    count, last = 0, -gap
    for i in range(ONSET_LOOKBACK, len(levels_db)):
        if i - last >= gap and levels_db[i] - levels_db[i - ONSET_LOOKBACK : i].min() >= ONSET_RISE_DB:
            count, last = count + 1, i
    return count / (len(levels_db) * FRAME_S)


def tilt_db_per_octave(x: np.ndarray, rate: int) -> float:
    """Slope of the octave-band levels over log2 frequency, dB per octave (pink noise ≈ −3 … 0)."""
    power = np.abs(np.fft.rfft(x)) ** 2
    freqs = np.fft.rfftfreq(len(x), 1.0 / rate)
    bands = [power[(freqs >= f / np.sqrt(2)) & (freqs < f * np.sqrt(2))].sum() for f in OCTAVES_HZ]
    levels = 10.0 * np.log10(np.maximum(bands, 1e-20))
    return float(np.polyfit(np.log2(OCTAVES_HZ), levels, 1)[0])


def spectrogram_stats(x16: np.ndarray) -> dict[str, float]:
    """Statistics of the spectrogram of the second second of the looped clip at AGENT_HZ (the
    first reaches into the silence before time 0 once reverberation is added), both ears alike."""
    second = looped(x16, 2 * AGENT_HZ)[AGENT_HZ:]
    spec = avsim.spectrogram(np.stack([second, second]), AGENT_HZ)[:, :, 0]
    rows_hz = np.arange(spec.shape[0]) * 4 * AGENT_HZ / 512  # lowest bin of each pooled row
    return {
        "spec_mean": float(spec.mean()),
        "spec_std": float(spec.std()),
        "spec_near_zero": float(np.mean(spec < NEAR_ZERO)),
        "spec_above_2k": float(spec[rows_hz >= HIGH_HZ].sum() / max(float(spec.sum()), 1e-12)),
    }


def clip_stats(x44: np.ndarray, x16: np.ndarray) -> dict[str, float]:
    """Every figure of one clip, from its samples at NATIVE_HZ and at AGENT_HZ."""
    x = x44.astype(np.float64)
    rms = float(np.sqrt(np.mean(x**2)))
    spectrum = spectrum_stats(x, NATIVE_HZ)
    power = np.abs(np.fft.rfft(x)) ** 2
    power[0] = 0.0
    freqs = np.fft.rfftfreq(len(x), 1.0 / NATIVE_HZ)
    spread = np.sqrt((power * (freqs - spectrum["centroid_hz"]) ** 2).sum() / max(power.sum(), 1e-20))
    loop = looped(x, max(LOOPED_S * NATIVE_HZ, len(x) + NATIVE_HZ))
    levels = frame_levels_db(loop, NATIVE_HZ)
    return {
        "duration_s": len(x) / NATIVE_HZ,
        "level_dbfs": 20.0 * np.log10(max(rms, 1e-10)),
        "crest_db": 20.0 * np.log10(max(float(np.abs(x).max()), 1e-10) / max(rms, 1e-10)),
        "centroid_hz": spectrum["centroid_hz"],
        "bandwidth_hz": float(spread),
        "tilt_db_oct": tilt_db_per_octave(x, NATIVE_HZ),
        "onsets_per_s": onsets_per_s(levels),
        "silent_share": float(np.mean(levels < SILENCE_DB)),
        **spectrogram_stats(x16.astype(np.float32)),
    }


def group_of(category: str) -> str | None:
    """The coarse group (`recordings.GROUPS`) of a bank category, None for none."""
    return next((g for g, members in GROUPS.items() if category in members), None)


def bank_figures() -> list[dict[str, object]]:
    """Per built-in sound: name, group, split and figures; the heard telephone in group `heard`."""
    rows = []
    for name in avsim.sound_names():
        info = avsim.sound_info(name)
        group = "heard" if name == "telephone" else group_of(info["category"])
        stats = clip_stats(avsim.sound_samples(name, NATIVE_HZ), avsim.sound_samples(name, AGENT_HZ))
        rows.append({"name": name, "group": group, "split": info["split"], **stats})
    return rows


def recording_figures(root: Path, part: str) -> list[dict[str, object]]:
    """Per recording of `part` (`dev` or `held_out`): name, group, length group and figures."""
    rows = []
    for entry in load_manifest(root):
        if entry["part"] != part:
            continue
        path = root / part / "test" / str(entry["file"])
        x44, _ = avsim.load_wav(path, NATIVE_HZ)
        x16, _ = avsim.load_wav(path, AGENT_HZ)
        stats = clip_stats(x44, x16)
        rows.append({"name": entry["file"], "group": entry["group"], "length": entry["length"], **stats})
    return rows


def ranges(rows: list[dict[str, object]], key: str) -> tuple[float, float, float]:
    """10th percentile, median and 90th percentile of figure `key` over `rows`."""
    values = np.array([float(r[key]) for r in rows])  # type: ignore[arg-type]
    lo, mid, hi = np.percentile(values, [10, 50, 90])
    return float(lo), float(mid), float(hi)


def recording_ranges(real: list[dict[str, object]]) -> dict[str, dict[str, list[float]]]:
    """[p10, median, p90] of every figure over all recordings (`all`) and per group with at least
    MIN_GROUP recordings, rounded: the ranges the bank's statistics are tested against."""
    cells = {"all": real}
    for group in GROUPS:
        members = [r for r in real if r["group"] == group]
        if len(members) >= MIN_GROUP:
            cells[group] = members
    return {
        cell: {key: [round(v, 4) for v in ranges(members, key)] for key, _, _ in COLUMNS}
        for cell, members in cells.items()
    }


def table(real: list[dict[str, object]], bank: list[dict[str, object]]) -> str:
    """Medians per group, a `real` and a `bank` row each, then all sounds and the length groups."""
    header = "| group | set | n | " + " | ".join(title for _, title, _ in COLUMNS) + " |"
    lines = [header, "|---|---|---:|" + "---:|" * len(COLUMNS)]

    def row(label: str, which: str, members: list[dict[str, object]]) -> None:
        if not members:
            lines.append(f"| {label} | {which} | 0 |" + " |" * len(COLUMNS))
            return
        cells = [format(ranges(members, key)[1], fmt) for key, _, fmt in COLUMNS]
        lines.append(f"| {label} | {which} | {len(members)} | " + " | ".join(cells) + " |")

    for group in GROUPS:
        row(group, "real", [r for r in real if r["group"] == group])
        row(group, "bank", [r for r in bank if r["group"] == group])
    row("telephone (heard)", "bank", [r for r in bank if r["group"] == "heard"])
    row("all", "real", real)
    row("all", "bank", bank)
    row("all", "bank test split", [r for r in bank if r["split"] == "test"])
    row("short (< 1.5 s)", "real", [r for r in real if r.get("length") == "short"])
    row("long (≥ 2 s)", "real", [r for r in real if r.get("length") == "long"])
    return "\n".join(lines)


def plot(real: list[dict[str, object]], bank: list[dict[str, object]], path: Path) -> None:
    """One small panel per figure: each group's recordings (dots, left) and bank sounds (right)."""
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    groups = list(GROUPS)
    fig, axes = plt.subplots(3, 4, figsize=(13, 8.5))
    rng = np.random.default_rng(0)
    for ax, (key, title, _) in zip(axes.flat, COLUMNS, strict=True):
        for i, group in enumerate(groups):
            for offset, rows, colour in ((-0.18, real, "tab:orange"), (0.18, bank, "tab:blue")):
                values = [float(r[key]) for r in rows if r["group"] == group]  # type: ignore[arg-type]
                jitter = rng.uniform(-0.08, 0.08, len(values))
                ax.plot(i + offset + jitter, values, ".", color=colour, ms=3, alpha=0.7)
        heard = [float(r[key]) for r in bank if r["group"] == "heard"]  # type: ignore[arg-type]
        ax.plot([groups.index("phones") + 0.18] * len(heard), heard, "k*", ms=7)
        if key in ("centroid_hz", "bandwidth_hz", "duration_s"):
            ax.set_yscale("log")
        ax.set_title(title, fontsize=9)
        ax.set_xticks(range(len(groups)), groups, rotation=60, fontsize=7)
        ax.tick_params(axis="y", labelsize=7)
    axes.flat[0].plot([], [], ".", color="tab:orange", label="recordings (DEV)")
    axes.flat[0].plot([], [], ".", color="tab:blue", label="bank")
    axes.flat[0].plot([], [], "k*", label="heard telephone")
    axes.flat[0].legend(fontsize=7, loc="upper left")
    fig.tight_layout()
    path.parent.mkdir(parents=True, exist_ok=True)
    fig.savefig(path, dpi=72)
    plt.close(fig)
    # A palette of 64 colours keeps the committed PNG small (the plot has a handful of colours).
    from PIL import Image

    Image.open(path).convert("RGB").quantize(64).save(path, optimize=True)


def main() -> None:
    parser = argparse.ArgumentParser(
        description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter
    )
    parser.add_argument(
        "--root", type=Path, default=DEFAULT_ROOT, help="where recordings.py installed the set"
    )
    parser.add_argument("--part", choices=("dev", "held_out"), default="dev", help="which recordings (dev)")
    parser.add_argument("--plot", type=Path, help="write the figure panels to this PNG")
    parser.add_argument("--save", type=Path, help="write the per-sound figures to this JSON file")
    parser.add_argument("--ranges", type=Path, help=f"write the recordings' ranges (as {RANGES.name})")
    args = parser.parse_args()
    if not installed(args.root):
        raise SystemExit(f"no recordings under {args.root}: run `python benchmarks/recordings.py install`")
    real = recording_figures(args.root, args.part)
    bank = bank_figures()
    print(table(real, bank))
    if args.plot is not None:
        plot(real, bank, args.plot)
    if args.save is not None:
        args.save.write_text(json.dumps({"real": real, "bank": bank}, indent=1))
    if args.ranges is not None:
        cells = recording_ranges(real)
        # One line per figure: the file is read in reviews.
        lines = [
            f'  "{cell}": {{\n' + ",\n".join(f'    "{k}": {json.dumps(v)}' for k, v in fig.items()) + "\n  }"
            for cell, fig in cells.items()
        ]
        args.ranges.write_text("{\n" + ",\n".join(lines) + "\n}\n")


if __name__ == "__main__":
    main()
