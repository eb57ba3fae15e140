"""Per-step audio observation: avsim vs the SoundSpaces 1.0 path, on the same RIRs and sound.

SoundSpaces (``soundspaces/simulator.py``, ``_compute_audiogoal`` + ``compute_spectrogram``) per step
convolves the source segment that reaches second t (previous tail + current second) with the
current binaural RIR using ``scipy.signal.fftconvolve`` per channel, then per channel
``librosa.stft`` (n_fft 512, hop 160, win 400) → ``np.abs`` → ``block_reduce((4, 4), np.mean)``
→ ``np.log1p``. avsim does the same with overlap-save on cached spectra (RIR spectrum once per
pose, source spectra per loop phase) and its own spectrogram.

    python benchmarks/step_audio_vs_soundspaces.py [--steps 200] [--repeats 5]

Reports ms/step, wall and thread CPU time (best of ``--repeats`` runs of ``--steps`` steps) and the
ratios, at 16 kHz and
44.1 kHz, for 0.5 s and 1 s RIRs (exponentially decaying noise, two channels).
"""

import argparse
import time

import librosa
import numpy as np
import scipy.signal
from skimage.measure import block_reduce

import avsim
from avsim._native import _testing


def decaying_noise_rir(seconds: float, sample_rate: int, seed: int) -> np.ndarray:
    rng = np.random.default_rng(seed)
    length = int(seconds * sample_rate)
    decay = np.exp(-np.arange(length) / (0.1 * sample_rate))
    return (rng.normal(size=(2, length)) * decay * 0.3).astype(np.float32)


def soundspaces_step(looped: np.ndarray, rir: np.ndarray, t: int, sample_rate: int) -> np.ndarray:
    """One SoundSpaces step: convolution of the segment reaching second t, then the spectrogram."""
    length = rir.shape[1]
    start = t * sample_rate - length + 1
    if start < 0:
        segment = looped[: (t + 1) * sample_rate]
        waveform = np.array([scipy.signal.fftconvolve(segment, h)[t * sample_rate :] for h in rir])
        waveform = waveform[:, :sample_rate]
    else:
        segment = looped[start : (t + 1) * sample_rate]
        waveform = np.array([scipy.signal.fftconvolve(segment, h, mode="valid") for h in rir])
    channels = []
    for channel in waveform:
        stft = np.abs(librosa.stft(channel, n_fft=512, hop_length=160, win_length=400))
        channels.append(np.log1p(block_reduce(stft, block_size=(4, 4), func=np.mean)))
    return np.stack(channels, axis=-1)


def best_of(repeats: int, fn, *args) -> tuple[float, float]:
    """Best wall time and best CPU time of this thread over ``repeats`` calls of ``fn(*args)``, s.

    Everything timed runs on the calling thread (avsim releases the GIL but does not spawn
    threads; scipy's and librosa's FFTs are single-threaded), so the thread's CPU time is the cost
    without the waiting that a loaded machine adds to wall time."""
    best_wall, best_cpu = float("inf"), float("inf")
    for _ in range(repeats):
        wall, cpu = time.perf_counter(), time.thread_time()
        fn(*args)
        best_wall = min(best_wall, time.perf_counter() - wall)
        best_cpu = min(best_cpu, time.thread_time() - cpu)
    return best_wall, best_cpu


def binding_steps(sound: np.ndarray, rir: np.ndarray, steps: int, sample_rate: int) -> None:
    """Steps through the per-call binding (no cached spectra: RIR FFT and planning every call)."""
    for t in range(steps):
        avsim.spectrogram(_testing.step_audio(sound, rir, t, sample_rate), sample_rate)


def soundspaces_steps(looped: np.ndarray, rir: np.ndarray, steps: int, sample_rate: int) -> None:
    for t in range(steps):
        soundspaces_step(looped, rir, t, sample_rate)


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--steps", type=int, default=200, help="steps per timed run")
    parser.add_argument("--repeats", type=int, default=5, help="timed runs; the best is reported")
    parser.add_argument("--sound", default="telephone", help="bank sound used as the source")
    args = parser.parse_args()

    header = ["rate", "rir", "avsim wall", "avsim cpu", "binding wall", "binding cpu"]
    header += ["soundspaces wall", "soundspaces cpu", "ratio wall", "ratio cpu"]
    widths = [6, 5, 11, 10, 13, 12, 17, 16, 11, 10]
    print("ms per step (best of repeats); binding = per-call step_audio + spectrogram, no caches")
    print(" ".join(f"{h:>{w}}" for h, w in zip(header, widths, strict=True)))
    for sample_rate in (16000, 44100):
        sound = avsim.sound_samples(args.sound, sample_rate)
        steps = args.steps
        looped = np.tile(sound, -(-(steps + 2) * sample_rate // len(sound)))
        for rir_seconds in (0.5, 1.0):
            rir = decaying_noise_rir(rir_seconds, sample_rate, seed=7)
            # Agreement check at the last step before timing.
            ours = _testing.step_audio_loop(sound, rir, steps, sample_rate)
            theirs = soundspaces_step(looped, rir, steps - 1, sample_rate)
            max_diff = float(np.abs(ours - theirs).max())
            assert max_diff < 1e-4, f"avsim and SoundSpaces disagree by {max_diff}"

            few = max(steps // 10, 5)
            avsim_s = best_of(args.repeats, _testing.step_audio_loop, sound, rir, steps, sample_rate)
            binding_s = best_of(args.repeats, binding_steps, sound, rir, few, sample_rate)
            soundspaces_s = best_of(args.repeats, soundspaces_steps, looped, rir, few, sample_rate)
            results = [1e3 * avsim_s[i] / steps for i in (0, 1)]
            results += [1e3 * binding_s[i] / few for i in (0, 1)]
            results += [1e3 * soundspaces_s[i] / few for i in (0, 1)]
            cells = [f"{sample_rate}", f"{rir_seconds}s"] + [f"{v:.3f}" for v in results]
            cells += [f"{results[4] / results[0]:.1f}x", f"{results[5] / results[1]:.1f}x"]
            print(" ".join(f"{c:>{w}}" for c, w in zip(cells, widths, strict=True)))


if __name__ == "__main__":
    main()
