"""avsim.binaural_rir from Python: shapes, dtypes, errors, and reverberation time against Eyring's
formula and pyroomacoustics for the same shoebox."""

import numpy as np
import pytest

import avsim
from reference_acoustics import eyring_rt60

SR = 16000


def test_shape_dtype_and_channel_order():
    scene = avsim.Scene.shoebox((6.0, 3.0, 5.0), [0.3])
    listener = (4.0, 1.25, 2.5)
    source = (1.0, 1.25, 2.5)  # −x of the listener: on the left when facing −z (yaw 0)
    h = avsim.binaural_rir(scene, source, listener, 0.0, sample_rate=SR, quality="fast")
    assert h.dtype == np.float32 and h.ndim == 2 and h.shape[0] == 2
    assert 0.1 * SR <= h.shape[1] <= 1.0 * SR
    assert np.all(np.isfinite(h))
    onset = int(3.0 / 343.0 * SR)
    left, right = (np.abs(h[c, onset - 20 : onset + 40]).max() for c in (0, 1))
    assert left > right, "channel 0 is the left ear, nearer the source"
    h44 = avsim.binaural_rir(scene, source, listener, 0.0, sample_rate=44100, quality="fast")
    assert abs(h44.shape[1] / 44100 - h.shape[1] / SR) < 0.02
    again = avsim.binaural_rir(scene, source, listener, 0.0, sample_rate=SR, quality="fast")
    assert np.array_equal(h, again), "deterministic"


@pytest.mark.parametrize(
    ("kwargs", "match"),
    [
        ({"source": (float("nan"), 1.0, 1.0)}, "source"),
        ({"receiver": (9.0, 1.25, 1.0)}, "receiver"),
        ({"source": (2.0, 0.0, 2.0)}, "source"),  # on the floor
        ({"sample_rate": 0}, "sample_rate"),
        ({"sample_rate": -16000}, "sample_rate"),
        ({"sample_rate": 500000}, "sample_rate"),
        ({"sample_rate": 300000}, "sample_rate"),
        ({"yaw": float("inf")}, "yaw"),
        ({"quality": "best"}, "quality"),
    ],
)
def test_bad_inputs_raise_value_error_naming_the_value(kwargs, match):
    scene = avsim.Scene.shoebox((5.0, 3.0, 4.0), [0.3])
    args = {"source": (1.0, 1.25, 1.0), "receiver": (3.0, 1.25, 2.0), "yaw": 0.0, "sample_rate": SR}
    args["quality"] = "fast"
    args.update(kwargs)
    with pytest.raises(ValueError, match=match):
        avsim.binaural_rir(
            scene, args["source"], args["receiver"], args["yaw"], args["sample_rate"], args["quality"]
        )


def _broadband_rt60(h):
    pra = pytest.importorskip("pyroomacoustics")
    return pra.experimental.measure_rt60(h, fs=SR, decay_db=30)


@pytest.mark.parametrize("alpha", [0.2, 0.3])
def test_shoebox_rt60_agrees_with_eyring_and_pyroomacoustics(alpha, reference_room):
    """Broadband T30 (pyroomacoustics' own `measure_rt60`, the same estimator on both RIRs) of
    avsim's left ear and of pyroomacoustics' ISM + ray-tracing hybrid for the same 5 × 3 × 4 m room
    (absorption `alpha`, scattering 0.1, air absorption): avsim within 15 % of Eyring and of
    pyroomacoustics. (pyroomacoustics' ray tracer is not seeded; its own distance from Eyring is
    only sanity-checked, at 25 %.)

    Why 15 %: Eyring assumes a diffuse field, which a shoebox with 10 % scattering only approaches;
    both simulators scatter rays stochastically, and the broadband decay mixes bands that air
    absorbs differently (8 kHz decays faster than Eyring's 1 kHz value). Measured deviations are
    ≤ 6 % for these two absorptions (docs/BENCHMARKS.md "Acoustics"; α = 0.5 is covered by the Rust
    test with diffuse walls)."""
    size = (5.0, 3.0, 4.0)
    source, receiver = (1.5, 1.4, 1.4), (3.5, 1.25, 2.4)
    scene = avsim.Scene.shoebox(size, [alpha])
    h = avsim.binaural_rir(scene, source, receiver, 30.0, sample_rate=SR, quality="accurate")
    ours = _broadband_rt60(h[0])
    theirs = _broadband_rt60(reference_room(size, alpha, source, receiver, SR)[0])
    eyring = eyring_rt60(size, alpha)
    assert abs(ours / eyring - 1) < 0.15, (ours, eyring)
    assert abs(theirs / eyring - 1) < 0.25, (theirs, eyring)
    assert abs(ours / theirs - 1) < 0.15, (ours, theirs)


def test_direct_path_delay_matches_distance():
    scene = avsim.Scene.shoebox((20.0, 10.0, 20.0), [1.0])  # fully absorbing: only the direct sound
    source, receiver = (10.0, 5.0, 5.0), (10.0, 5.0, 5.0 + 4.2875)  # 200 samples at 16 kHz
    h = avsim.binaural_rir(scene, source, receiver, 0.0, sample_rate=SR, quality="fast")
    assert abs(int(np.argmax(np.abs(h[0]))) - 4.2875 / 343.0 * SR) <= 1
    assert abs(int(np.argmax(np.abs(h[1]))) - 4.2875 / 343.0 * SR) <= 1
