"""A folder of the user's own sounds, as ``sounds="files"`` reads it: ``train/`` and ``val/`` of WAV
tones at 22.05 kHz (resampled to the env's rate), and a file that is not a sound."""

from __future__ import annotations

from pathlib import Path

import numpy as np
from scipy.io import wavfile


def write_tone(path: Path, hz: float, rate: int = 22_050, channels: int = 2) -> None:
    """One second of a ``hz`` sine, 16-bit, ``channels`` channels, at ``rate`` Hz."""
    t = np.arange(rate) / rate
    wave = (0.5 * np.sin(2 * np.pi * hz * t) * 32767).astype(np.int16)
    wavfile.write(path, rate, np.stack([wave] * channels, axis=1) if channels > 1 else wave)


def write_sound_dir(root: Path) -> Path:
    """``root/train``: kettle (500 Hz), doorbell (1 kHz) and a notes.txt; ``root/val``: cat (500 Hz)."""
    for split, names in {"train": ["kettle", "doorbell"], "val": ["cat"]}.items():
        (root / split).mkdir(parents=True)
        for k, name in enumerate(names):
            write_tone(root / split / f"{name}.wav", 500.0 * (k + 1))
    (root / "train" / "notes.txt").write_text("not a sound")  # ignored: not .wav
    return root
