"""The audio observation against its references: librosa + skimage for the spectrogram, scipy for
the per-step convolution, soundfile / scipy.io.wavfile for WAV loading."""

from pathlib import Path

import librosa
import numpy as np
import pytest
import scipy.io.wavfile
import scipy.signal
from skimage.measure import block_reduce

import avsim
from avsim._native import _testing


def reference_spectrogram(waveform: np.ndarray) -> np.ndarray:
    """SoundSpaces' audio observation: per channel |STFT| → 4×4 mean pooling → log1p, stacked last."""
    channels = []
    for channel in waveform:
        stft = np.abs(librosa.stft(channel, n_fft=512, hop_length=160, win_length=400))
        channels.append(np.log1p(block_reduce(stft, (4, 4), np.mean)))
    return np.stack(channels, axis=-1)


@pytest.mark.parametrize(("sample_rate", "frames"), [(16000, 26), (44100, 69)])
def test_spectrogram_matches_librosa_on_noise(sample_rate: int, frames: int) -> None:
    rng = np.random.default_rng(0)
    waveform = rng.uniform(-1, 1, size=(2, sample_rate)).astype(np.float32)
    ours = avsim.spectrogram(waveform, sample_rate)
    expected = reference_spectrogram(waveform)
    assert ours.shape == (65, frames, 2) == expected.shape
    assert ours.dtype == np.float32
    np.testing.assert_allclose(ours, expected, atol=1e-4, rtol=0)


@pytest.mark.parametrize("sample_rate", [16000, 44100])
def test_spectrogram_matches_librosa_on_a_bank_sound(sample_rate: int) -> None:
    samples = avsim.sound_samples("speech_1", sample_rate)[:sample_rate]
    waveform = np.stack([samples, 0.5 * samples[::-1]]).astype(np.float32)
    np.testing.assert_allclose(
        avsim.spectrogram(waveform, sample_rate), reference_spectrogram(waveform), atol=1e-4, rtol=0
    )


def test_spectrogram_odd_length_and_float64() -> None:
    rng = np.random.default_rng(1)
    waveform = rng.normal(size=(2, 12345))
    np.testing.assert_allclose(
        avsim.spectrogram(waveform, 16000),
        reference_spectrogram(waveform.astype(np.float32)),
        atol=1e-4,
        rtol=0,
    )


def looped_step(sound: np.ndarray, rir: np.ndarray, t: int, sample_rate: int) -> np.ndarray:
    """Second t of the looped sound convolved with the RIR, by scipy on the whole prefix."""
    total = (t + 1) * sample_rate
    reps = -(-total // len(sound))
    looped = np.tile(sound.astype(np.float64), reps)[:total]
    out = [scipy.signal.fftconvolve(looped, h.astype(np.float64))[t * sample_rate : total] for h in rir]
    return np.stack(out)


@pytest.mark.parametrize("rir_seconds", [0.3, 1.4])
def test_step_audio_matches_fftconvolve_of_the_looped_sound(rir_seconds: float) -> None:
    sample_rate = 16000
    rng = np.random.default_rng(2)
    sound = avsim.sound_samples("telephone", sample_rate)
    length = int(rir_seconds * sample_rate)
    decay = np.exp(-np.arange(length) / (0.1 * sample_rate))
    rir = (0.3 * rng.normal(size=(2, length)) * decay).astype(np.float32)
    for t in [0, 1, 2, 5]:
        ours = _testing.step_audio(sound, rir, t, sample_rate)
        assert ours.shape == (2, sample_rate)
        assert ours.dtype == np.float32
        np.testing.assert_allclose(ours, looped_step(sound, rir, t, sample_rate), atol=1e-5, rtol=0)


def test_the_env_hears_the_looped_sound_through_its_goals_rirs() -> None:
    # The env plans each goal's convolution for its longest RIR (shorter FFTs in rooms that decay
    # sooner); whatever the plan, the binaural second is the looped sound through the goal's RIRs.
    sample_rate = 16000
    envs = avsim.AudioGoalVectorEnv(
        8, sensors=("waveform",), num_scenes=2, sources_per_scene=3, sample_rate=sample_rate, seed=4
    )
    obs, _ = envs.reset(seed=4)
    at_reset = obs["waveform"].copy()
    turn_left, turn_right = avsim.ACTION_NAMES.index("TURN_LEFT"), avsim.ACTION_NAMES.index("TURN_RIGHT")
    envs.step(np.full(8, turn_left))
    obs, *_ = envs.step(np.full(8, turn_right))  # back at the start pose, step 2
    rir_seconds = []
    for i, episode in enumerate(envs._native.current_episodes()):
        scene, goal = str(episode["scene"]), int(episode["goal_node"])
        rirs = _testing.goal_rirs(envs._native, scene, goal)
        rir = rirs[int(episode["start_node"]), int(episode["start_heading"])]
        sound = avsim.sound_samples(str(episode["sound"]), sample_rate)
        for t, heard in [(0, at_reset[i]), (2, obs["waveform"][i])]:
            np.testing.assert_allclose(heard, looped_step(sound, rir, t, sample_rate), atol=2e-5, rtol=0)
        rir_seconds.append((np.abs(rirs).max(axis=(0, 1, 2)) > 0).nonzero()[0].max() / sample_rate)
    envs.close()
    assert min(rir_seconds) < 0.8 < max(rir_seconds), rir_seconds  # short and full plans both ran


def test_step_audio_loop_returns_the_last_steps_spectrogram() -> None:
    sample_rate = 16000
    rng = np.random.default_rng(3)
    sound = rng.uniform(-0.5, 0.5, size=7000).astype(np.float32)
    rir = (rng.normal(size=(2, 4000)) * np.exp(-np.arange(4000) / 800)).astype(np.float32)
    last = _testing.step_audio_loop(sound, rir, 4, sample_rate)
    expected = avsim.spectrogram(_testing.step_audio(sound, rir, 3, sample_rate), sample_rate)
    np.testing.assert_allclose(last, expected, atol=1e-5)
    assert "_step_audio" not in avsim.__all__


def test_sound_bank_surface() -> None:
    names = avsim.sound_names()
    assert len(names) == 102
    splits = {s: avsim.sound_names(s) for s in ("train", "val", "test")}
    assert [len(splits[s]) for s in ("train", "val", "test")] == [73, 11, 18]
    assert set().union(*splits.values()) == set(names)
    assert "telephone" in splits["train"]
    info = avsim.sound_info("telephone")
    assert info == {"name": "telephone", "category": "telephone", "split": "train"}
    assert len({avsim.sound_info(n)["category"] for n in names}) >= 18
    samples = avsim.sound_samples("telephone")
    assert samples.dtype == np.float32 and samples.ndim == 1
    assert 1.0 <= len(samples) / 16000 <= 10.0
    # A bell ringer: gongs at 1150 and 1420 Hz whose partials and strike clicks put much of the
    # energy above 2 kHz, where a head casts a shadow (a pure 440 + 480 Hz tone would not).
    power = np.abs(np.fft.rfft(samples)) ** 2
    freqs = np.fft.rfftfreq(len(samples), 1 / 16000)
    assert freqs[np.argmax(power)] > 1000
    assert power[freqs >= 2000].sum() > 0.4 * power.sum()
    assert power[freqs < 500].sum() < 0.02 * power.sum()


def write_stereo(path: Path, sample_rate: int, data: np.ndarray, writer: str) -> None:
    if writer == "soundfile":
        import soundfile

        subtype = "PCM_16" if data.dtype == np.int16 else "FLOAT"
        soundfile.write(path, data, sample_rate, subtype=subtype)
    else:
        scipy.io.wavfile.write(path, sample_rate, data)


@pytest.mark.parametrize("writer", ["soundfile", "scipy"])
@pytest.mark.parametrize("dtype", [np.int16, np.float32])
def test_load_wav_stereo_22k(tmp_path: Path, writer: str, dtype: type) -> None:
    if writer == "soundfile":
        pytest.importorskip("soundfile")
    sample_rate = 22050
    t = np.arange(sample_rate) / sample_rate
    stereo = np.stack([0.5 * np.sin(2 * np.pi * 440 * t), 0.25 * np.cos(2 * np.pi * 300 * t)], axis=1)
    data = (stereo * 32767).astype(np.int16) if dtype == np.int16 else stereo.astype(np.float32)
    path = tmp_path / f"{writer}.wav"
    write_stereo(path, sample_rate, data, writer)
    samples, rate = avsim.load_wav(path)
    assert rate == sample_rate
    expected = data.astype(np.float64).mean(axis=1) / (32768 if dtype == np.int16 else 1)
    np.testing.assert_allclose(samples, expected, atol=1e-6)
    resampled, rate16 = avsim.load_wav(str(path), sample_rate=16000)
    assert rate16 == 16000 and len(resampled) == 16000


def test_bad_inputs_raise(tmp_path: Path) -> None:
    with pytest.raises(OSError, match=r"missing\.wav"):
        avsim.load_wav(tmp_path / "missing.wav")
    junk = tmp_path / "junk.wav"
    junk.write_bytes(b"not a wav file")
    with pytest.raises(ValueError, match=r"junk\.wav"):
        avsim.load_wav(junk)
    with pytest.raises(ValueError, match="7000"):
        avsim.spectrogram(np.zeros((2, 100), np.float32), 7000)
    with pytest.raises(ValueError, match="waveform"):
        avsim.spectrogram(np.zeros((3, 100), np.float32), 16000)
    with pytest.raises(ValueError, match="no_such_sound"):
        avsim.sound_info("no_such_sound")
    with pytest.raises(ValueError, match="'holdout'"):
        avsim.sound_names("holdout")
    with pytest.raises(ValueError, match="1000"):
        avsim.sound_samples("telephone", 1000)
    with pytest.raises(ValueError, match="rir"):
        _testing.step_audio(np.ones(10, np.float32), np.ones((1, 10), np.float32), 0, 16000)
    with pytest.raises(ValueError, match="sound"):
        _testing.step_audio(np.ones(0, np.float32), np.ones((2, 10), np.float32), 0, 16000)
