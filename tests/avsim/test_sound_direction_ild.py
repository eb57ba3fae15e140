"""The heard sound's direction survives reverberation: with the source 1–3 m to the listener's
side (70–110°) in a furnished procedural home, the sign of the interaural level difference of the
spectrogram the agent sees tells which side it is on.

No learning: the ILD is the spectrogram's left-ear sum minus its right-ear sum (both `log1p` of
pooled magnitudes, as the policy gets them), over every row and frame of one steady second (second
`STEADY_S` of the looped sound through the full binaural RIR, as the env plays it). Positive means
left. The spectrogram keeps magnitudes only, so the side can reach it only this way (or as the
spectral shape of the head shadow, which a learned probe, `tests/test_sound_direction.py`, may use
too). A sound whose energy lies below ~1.5 kHz, where a head casts little shadow, is left near
chance however good the RIR; reverberation that arrives as much at the far ear as at the near one
dilutes the cue.

States: listener on a random node of the scene's navigation grid (ears 1.25 m up, as the agent's),
source on another node 1–3 m away (the same height), heading chosen so that the source lies at a
random bearing in 70–110° to a random side. Everything is seeded; the RIRs are the env's ("fast",
as in training; 16 kHz).
"""

from __future__ import annotations

from functools import cache

import numpy as np
import pytest

import avsim
from avsim._native import _testing

#: Agent's sample rate, Hz, and the RIR quality the env trains with.
SAMPLE_RATE_HZ = 16_000
QUALITY = "fast"
#: Procedural homes (seeds) and states drawn per home.
SCENE_SEEDS = (11, 12, 13)
STATES_PER_SCENE = 40
#: Source distance, metres, and bearing from straight ahead, degrees (either side).
DISTANCE_M = (1.0, 3.0)
BEARING_DEG = (70.0, 110.0)
#: Ears (and sources) above a navigation node, metres.
EAR_OFFSET_M = np.array([0.0, 1.25, 0.0])
#: The second of the looped sound analysed (its history is all looped sound, not silence).
STEADY_S = 3
#: Shares of states whose side the ILD's sign gets right that the tests require.
HEARD_MIN = 0.9
TEST_SOUNDS_MIN = 0.85


def yaw_facing(direction: np.ndarray) -> float:
    """Yaw (degrees) of a listener facing horizontal `direction` (x, z): 0 faces −z, 90 faces −x."""
    return float(np.degrees(np.arctan2(-direction[0], -direction[1])))


@cache
def states() -> list[tuple[np.ndarray, bool]]:
    """(binaural RIR (2, L), source on the left) per state, over every scene."""
    out = []
    rng = np.random.default_rng(2026)
    for seed in SCENE_SEEDS:
        scene = avsim.Scene.procedural(seed=seed, preset="replica")
        nodes = scene.nav_graph().positions.astype(np.float64)
        kept = 0
        while kept < STATES_PER_SCENE:
            receiver = nodes[rng.integers(len(nodes))]
            offsets = nodes[:, [0, 2]] - receiver[[0, 2]]
            distance = np.hypot(offsets[:, 0], offsets[:, 1])
            near = np.flatnonzero((distance >= DISTANCE_M[0]) & (distance <= DISTANCE_M[1]))
            if len(near) == 0:
                continue
            source = nodes[near[rng.integers(len(near))]]
            left = bool(rng.random() < 0.5)
            bearing = rng.uniform(*BEARING_DEG)
            # Turning left raises the yaw, so a source at bearing b on the left is faced at yaw − b.
            yaw = yaw_facing(source[[0, 2]] - receiver[[0, 2]]) + (-bearing if left else bearing)
            ear = receiver + EAR_OFFSET_M
            rir = avsim.binaural_rir(
                scene,
                source + EAR_OFFSET_M,
                ear,
                yaw,
                sample_rate=SAMPLE_RATE_HZ,
                quality=QUALITY,
            )
            out.append((rir, left))
            kept += 1
    return out


def heard_spectrogram(samples: np.ndarray, rir: np.ndarray) -> np.ndarray:
    """The (65, T, 2) spectrogram of second STEADY_S of `samples` looped through `rir`."""
    binaural = _testing.step_audio(samples, rir, STEADY_S, SAMPLE_RATE_HZ)
    return avsim.spectrogram(binaural, SAMPLE_RATE_HZ)


def ild_accuracy(name: str) -> float:
    """Share of states whose side the sign of the spectrogram's ILD gets right, for sound `name`."""
    samples = avsim.sound_samples(name, SAMPLE_RATE_HZ)
    right = 0
    for rir, left in states():
        spec = heard_spectrogram(samples, rir)
        ild = float(spec[:, :, 0].sum() - spec[:, :, 1].sum())
        right += (ild > 0) == left
    return right / len(states())


def test_states_are_balanced_and_to_the_side() -> None:
    labels = np.array([left for _, left in states()])
    assert len(labels) == len(SCENE_SEEDS) * STATES_PER_SCENE
    assert 0.35 <= labels.mean() <= 0.65, f"{labels.mean():.2f} of the sources on the left"
    # The yaw convention: facing a source puts it at bearing 0, so the ILD of a source dead
    # ahead is small next to one at the side (a check that the yaw is not off by 90°).
    assert yaw_facing(np.array([0.0, -1.0])) == pytest.approx(0.0)
    assert yaw_facing(np.array([-1.0, 0.0])) == pytest.approx(90.0)


def test_the_heard_telephone_tells_its_side_through_reverberation() -> None:
    accuracy = ild_accuracy("telephone")
    print(f"telephone: ILD sign right in {accuracy:.3f} of {len(states())} states")
    assert accuracy >= HEARD_MIN, f"the ILD gives the telephone's side in only {accuracy:.1%} of states"


def test_the_test_sounds_tell_their_side_through_reverberation() -> None:
    names = avsim.sound_names("test")
    per_sound = {name: ild_accuracy(name) for name in names}
    mean = float(np.mean(list(per_sound.values())))
    print("test sounds:", {k: round(v, 2) for k, v in per_sound.items()}, f"mean {mean:.3f}")
    assert mean >= TEST_SOUNDS_MIN, f"the ILD gives the test sounds' side in only {mean:.1%} of states"
