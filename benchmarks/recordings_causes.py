"""What in longer recordings an unheard agent misses: one property of the recordings changed at a time.

``benchmarks/recordings_gap.py`` finds the unheard cells losing more SR on longer recordings than on
short clips. This tests the same cells on the same first ``--episodes`` fixed test episodes (same
starts, goals and seeds) with the DEV part's longer recordings (``dev_long``: the part one may look
at; the HELD-OUT part stays for evaluation only), as they are and with one property moved towards
the bank's test sounds (``docs/BENCHMARKS.md``, "Real recordings vs the bank"):

- ``as-is``: the recordings;
- ``brighter``: a spectral tilt of +3 dB per octave about 1 kHz (±12 dB at most), the gap between
  the longer recordings' median tilt (−3.2 dB/octave) and the bank test split's (−0.2);
- ``short-clip``: the loudest 0.7 s of each recording alone, which the env loops as it loops a
  short clip (the short clips lose less);
- ``gated``: silent every other 0.25 s (10 ms ramps), as sparse as the bank's test sounds (61 % of
  their spectrogram near zero against the longer recordings' 23 %).

Every variant keeps each recording's RMS level. A property whose change closes most of the gap to
the bank is what the policy misses. The bank's side is ``recordings_gap.py``'s result for the same
cells and episodes (``<results>/<benchmark>/recordings/``), which must exist. Results go to
``<results>/<benchmark>/recordings_causes/<variant>-unheard-s<seed>.json`` (per-episode success,
SPL, SNA per variant); the modified WAVs to ``<recordings>/causes/<variant>/test/`` (derived
files, rebuilt when missing).

    python benchmarks/recordings_gap.py --preset cpu-bench-aided --results docs/results/aided \\
        --out runs/aided --seeds 0,1,2 --episodes 100 --reuse
    python benchmarks/recordings_causes.py --preset cpu-bench-aided --results docs/results/aided \\
        --out runs/aided --seeds 0,1,2 --episodes 100 --reuse
"""

from __future__ import annotations

import json
import sys
import wave
from collections.abc import Callable
from pathlib import Path

import numpy as np

sys.path.insert(0, str(Path(__file__).resolve().parent))
import recordings
import recordings_gap
from dmtf.stats import paired_bootstrap, t_half_width

DEV_LONG = "dev_long"
"""The DEV part's longer recordings, under the install root."""
TILT_DB_PER_OCTAVE = 3.0
TILT_LIMIT_DB = 12.0
CLIP_S = 0.7
GATE_S = 0.25
RAMP_S = 0.01


def read_wav(path: Path) -> tuple[np.ndarray, int]:
    """A mono 16-bit PCM WAV (as ``recordings.py install`` writes them) as float64 in [-1, 1]."""
    with wave.open(str(path), "rb") as w:
        if w.getnchannels() != 1 or w.getsampwidth() != 2:
            raise ValueError(
                f"{path}: {w.getnchannels()} channels of {8 * w.getsampwidth()} bits, not mono 16-bit"
            )
        data = np.frombuffer(w.readframes(w.getnframes()), "<i2")
        return data.astype(np.float64) / 32768.0, w.getframerate()


def write_wav(path: Path, signal: np.ndarray, rate: int) -> None:
    path.parent.mkdir(parents=True, exist_ok=True)
    with wave.open(str(path), "wb") as w:
        w.setnchannels(1)
        w.setsampwidth(2)
        w.setframerate(rate)
        w.writeframes((np.clip(signal, -1.0, 32767 / 32768) * 32768).astype("<i2").tobytes())


def _rms(x: np.ndarray) -> float:
    return float(np.sqrt(np.mean(x**2))) if x.size else 0.0


def _keep_level(y: np.ndarray, like: np.ndarray) -> np.ndarray:
    """``y`` at ``like``'s RMS, scaled down further if its peak would pass 0.99."""
    gain = _rms(like) / max(_rms(y), 1e-12)
    y = y * gain
    peak = float(np.max(np.abs(y))) if y.size else 0.0
    return y * (0.99 / peak) if peak > 0.99 else y


def brighter(x: np.ndarray, rate: int) -> np.ndarray:
    spectrum = np.fft.rfft(x)
    freqs = np.fft.rfftfreq(len(x), 1.0 / rate)
    gain_db = np.clip(
        TILT_DB_PER_OCTAVE * np.log2(np.maximum(freqs, 1.0) / 1000.0), -TILT_LIMIT_DB, TILT_LIMIT_DB
    )
    return _keep_level(np.fft.irfft(spectrum * 10 ** (gain_db / 20), n=len(x)), x)


def _ramps(n: int, rate: int) -> np.ndarray:
    ramp = min(int(RAMP_S * rate), n // 2)
    env = np.ones(n)
    if ramp:
        env[:ramp] = np.linspace(0.0, 1.0, ramp)
        env[n - ramp :] = np.linspace(1.0, 0.0, ramp)
    return env


def short_clip(x: np.ndarray, rate: int) -> np.ndarray:
    n = min(int(CLIP_S * rate), len(x))
    hop = max(1, int(0.05 * rate))
    starts = range(0, len(x) - n + 1, hop)
    start = max(starts, key=lambda s: _rms(x[s : s + n]))
    clip = x[start : start + n] * _ramps(n, rate)
    return _keep_level(clip, x)


def gated(x: np.ndarray, rate: int) -> np.ndarray:
    period = int(GATE_S * rate)
    gate = np.zeros(len(x))
    for start in range(0, len(x), 2 * period):
        n = min(period, len(x) - start)
        gate[start : start + n] = _ramps(n, rate)
    return _keep_level(x * gate, x)


TRANSFORMS: dict[str, Callable[[np.ndarray, int], np.ndarray]] = {
    "as-is": lambda x, rate: x,
    "brighter": brighter,
    "short-clip": short_clip,
    "gated": gated,
}
"""The variants of the DEV longer recordings, by name (see the module docs)."""


def prepare(root: Path, name: str) -> Path:
    """``root/causes/<name>/``, holding ``test/`` with every DEV longer recording through the
    transform ``name`` (built once)."""
    source = root / DEV_LONG / "test"
    files = sorted(source.glob("*.wav"))
    if not files:
        raise SystemExit(f"no WAVs in {source}: run `python benchmarks/recordings.py install`")
    out = root / "causes" / name
    for path in files:
        target = out / "test" / path.name
        if not target.is_file():
            signal, rate = read_wav(path)
            write_wav(target, TRANSFORMS[name](signal, rate), rate)
    return out


def main(argv: list[str] | None = None) -> int:
    ap = recordings_gap.parser(__doc__)
    args = ap.parse_args(argv)
    root = Path(args.recordings)
    if not recordings.installed(root):
        ap.error(f"no recordings under {root}: run `python benchmarks/recordings.py install`")
    bank_root = (
        Path(args.results) / args.benchmark / recordings_gap.results_folder("recordings", args.episodes)
    )
    bank: dict[int, dict[str, list[float]]] = {}
    for seed in args.seeds:
        path = bank_root / f"{args.variant}-unheard-s{seed}.json"
        if not path.is_file():
            ap.error(f"{path} is missing: run benchmarks/recordings_gap.py for seed {seed} first")
        bank[seed] = json.loads(path.read_text())["settings"]["bank"]
        if len(bank[seed]["success"]) != args.episodes:
            ap.error(f"{path} holds {len(bank[seed]['success'])} episodes, not --episodes {args.episodes}")

    dirs: dict[str, Path | None] = {name: prepare(root, name) for name in TRANSFORMS}
    folder = recordings_gap.results_folder("recordings_causes", args.episodes)
    per_seed = recordings_gap.test_seeds(args, folder, dirs)
    print(table(per_seed, bank, args.episodes))
    return 0


def table(
    per_seed: dict[int, dict[str, dict[str, list[float]]]],
    bank: dict[int, dict[str, list[float]]],
    episodes: int,
) -> str:
    """SR per variant (mean ± t interval over seeds, %), its gap to the bank and to ``as-is``."""
    seeds = sorted(per_seed)
    base = np.stack([bank[s]["success"] for s in seeds])
    as_is = np.stack([per_seed[s]["as-is"]["success"] for s in seeds])
    lines = [
        f"{len(seeds)} seeds × {episodes} fixed test episodes per variant (same episodes and seeds)",
        "",
        "| DEV longer recordings | SR | SR gap to the bank (points) | p | change from as-is (points) | p |",
        "|---|---|---|---|---|---|",
    ]
    bank_sr = [100 * float(np.mean(bank[s]["success"])) for s in seeds]
    lines.append(
        f"| the bank's test sounds | {np.mean(bank_sr):.1f} ± {t_half_width(bank_sr):.1f} | – | – | – | – |"
    )
    for name in TRANSFORMS:
        other = np.stack([per_seed[s][name]["success"] for s in seeds])
        sr = list(100 * other.mean(axis=1))
        cells = [f"{np.mean(sr):.1f} ± {t_half_width(sr):.1f}"]
        for reference in (base, as_is):
            if reference is as_is and name == "as-is":
                cells += ["–", "–"]
                continue
            gaps = 100 * (other.mean(axis=1) - reference.mean(axis=1))
            test = paired_bootstrap(other, reference, resamples=2000, seed=0)
            cells += [f"{gaps.mean():+.1f} ± {t_half_width(list(gaps)):.1f}", f"{test['p']:.3f}"]
        lines.append(f"| {name} | " + " | ".join(cells) + " |")
    return "\n".join(lines)


if __name__ == "__main__":
    sys.exit(main())
