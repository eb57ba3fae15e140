"""Your own sounds: ``sounds="files"`` with ``sound_dir`` (``train/``, ``val/``, ``test/`` of WAV
files) puts them into episodes, resampled to the env's rate; bad folders and files are named."""

from __future__ import annotations

from pathlib import Path

import numpy as np
import pytest

from user_sounds import write_sound_dir, write_tone

avsim = pytest.importorskip("avsim", reason="the avsim native module is not built (maturin develop)")

SMALL = dict(width=8, height=8, num_scenes=1, sources_per_scene=2, max_steps=20)


@pytest.fixture
def sound_dir(tmp_path: Path) -> Path:
    return write_sound_dir(tmp_path)


def test_episodes_use_the_wav_files_of_their_split(sound_dir: Path) -> None:
    for split, expected in (("train", {"kettle", "doorbell"}), ("val", {"cat"})):
        env = avsim.AudioGoalVectorEnv(8, split=split, sounds="files", sound_dir=str(sound_dir), **SMALL)
        obs, _ = env.reset(seed=0)
        seen = {e["sound"] for e in env.episodes()}
        for _ in range(40):
            env.step(np.ones(8, np.int64))
            seen |= {e["sound"] for e in env.episodes()}
        assert seen <= expected and seen, (split, seen)
        assert np.abs(obs["spectrogram"]).max() > 0  # the agent hears it
        env.close()


def test_the_user_sound_reaches_the_ears_at_the_env_rate(sound_dir: Path) -> None:
    """A 500 Hz tone recorded at 22.05 kHz, played at 16 kHz: the waveform's spectrum peaks at 500 Hz."""
    only = sound_dir / "one"
    (only / "train").mkdir(parents=True)
    write_tone(only / "train" / "hum.wav", 500.0)
    env = avsim.AudioGoalVectorEnv(1, sounds="files", sound_dir=str(only), sensors=("waveform",), **SMALL)
    obs, _ = env.reset(seed=0)
    left = np.asarray(obs["waveform"])[0, 0]
    spectrum = np.abs(np.fft.rfft(left * np.hanning(left.size)))
    assert np.fft.rfftfreq(left.size, 1 / 16_000)[spectrum.argmax()] == pytest.approx(500.0, abs=5.0)
    env.close()


def test_bad_sound_folders_and_files_are_named(tmp_path: Path, sound_dir: Path) -> None:
    with pytest.raises(ValueError, match="needs sound_dir"):
        avsim.AudioGoalVectorEnv(1, sounds="files", **SMALL)
    with pytest.raises(ValueError, match=r"sound_dir.*nowhere.*is not a folder"):
        avsim.AudioGoalVectorEnv(1, sounds="files", sound_dir=str(tmp_path / "nowhere"), **SMALL)
    with pytest.raises(ValueError, match=r"test.*holds no \.wav file for this split"):
        avsim.AudioGoalVectorEnv(1, split="test", sounds="files", sound_dir=str(sound_dir), **SMALL)
    (sound_dir / "val" / "broken.wav").write_bytes(b"RIFF\0\0\0\0WAVEjunk")
    with pytest.raises(ValueError, match=r"malformed WAV file .*broken\.wav"):
        avsim.AudioGoalVectorEnv(1, split="val", sounds="files", sound_dir=str(sound_dir), **SMALL)
    (sound_dir / "val" / "broken.wav").unlink()
    write_tone(sound_dir / "val" / "kettle.wav", 300.0)  # the same name as a train sound
    with pytest.raises(ValueError, match=r"kettle.wav.*another sound has this name"):
        avsim.AudioGoalVectorEnv(1, sounds="files", sound_dir=str(sound_dir), **SMALL)


def test_the_built_in_settings_ignore_the_user_sounds(sound_dir: Path) -> None:
    env = avsim.AudioGoalVectorEnv(4, split="val", sounds="multiple", sound_dir=str(sound_dir), **SMALL)
    env.reset(seed=0)
    assert "cat" not in {e["sound"] for e in env.episodes()}
    env.close()
