"""Type stubs of the native module ``avsim._native`` (written by hand, checked by tests)."""

import os
from typing import Literal

import numpy as np
import numpy.typing as npt

__version__: str

class Scene:
    """A 3D indoor scene (metres, y up)."""

    @staticmethod
    def shoebox(size: tuple[float, float, float], absorption: list[float]) -> Scene: ...
    @property
    def num_triangles(self) -> int: ...
    @property
    def name(self) -> str: ...
    @property
    def bounds(self) -> tuple[tuple[float, float, float], tuple[float, float, float]]: ...

# --- audio (avsim::audio) -------------------------------------------------------------------------

def spectrogram(
    waveform: npt.NDArray[np.float32] | npt.NDArray[np.float64], sample_rate: int
) -> npt.NDArray[np.float32]:
    """(2, N) binaural waveform at ``sample_rate`` Hz → (65, T, 2) float32 log-magnitude spectrogram
    (|STFT| n_fft 512, hop 160, Hann 400, centred; 4×4 mean pooling; log1p)."""

def sound_names(split: Literal["train", "val", "test"] | None = None) -> list[str]:
    """Names of the built-in sounds, all or those of one split (73/11/18)."""

def sound_info(name: str) -> dict[str, str]:
    """``{"name", "category", "split"}`` of a built-in sound."""

def sound_samples(name: str, sample_rate: int = 16000) -> npt.NDArray[np.float32]:
    """Mono float32 samples of a built-in sound at ``sample_rate`` Hz (8 kHz – 192 kHz)."""

def load_wav(
    path: str | os.PathLike[str], sample_rate: int | None = None
) -> tuple[npt.NDArray[np.float32], int]:
    """WAV file → (mono float32 samples, sample rate in Hz), resampled when ``sample_rate`` is given."""

def _step_audio(
    sound_samples: npt.NDArray[np.float32] | npt.NDArray[np.float64],
    rir: npt.NDArray[np.float32] | npt.NDArray[np.float64],
    t: int,
    sample_rate: int,
) -> npt.NDArray[np.float32]:
    """Test hook: second ``t`` of the looped sound through the (2, L) RIR → (2, sample_rate)."""

def _step_audio_loop(
    sound_samples: npt.NDArray[np.float32] | npt.NDArray[np.float64],
    rir: npt.NDArray[np.float32] | npt.NDArray[np.float64],
    num_steps: int,
    sample_rate: int,
) -> npt.NDArray[np.float32]:
    """Benchmark hook: steps 0 … num_steps−1 with cached spectra → the last (65, T, 2) spectrogram."""
