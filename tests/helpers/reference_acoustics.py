"""What avsim's shoebox acoustics are checked against (``tests/avsim/test_acoustics.py``,
``benchmarks/acoustics_vs_pyroomacoustics.py``): Eyring's formula and the same room in
pyroomacoustics. Sizes and positions are in avsim's frame (metres, y up)."""

from __future__ import annotations

import time

import numpy as np

AIR_1K = 0.001082
"""Air's energy attenuation per metre at 1 kHz (ISO 9613-1, 20 °C, 50 % RH)."""


def eyring_rt60(size, alpha, air_m=AIR_1K):
    """Eyring's reverberation time (s) of a ``size`` (x, y, z) room of absorption ``alpha``, with air
    absorption ``air_m`` per metre."""
    x, y, z = size
    volume, surface = x * y * z, 2 * (x * y + y * z + x * z)
    return 0.161 * volume / (-surface * np.log(1 - alpha) + 4 * air_m * volume)


def pyroomacoustics_rir(size, alpha, source, receiver, sample_rate):
    """pyroomacoustics' RIR of the shoebox (ISM order 3 + ray tracing, absorption ``alpha``,
    scattering 0.1, air absorption) from ``source`` to an omnidirectional ``receiver``, and the
    seconds its ``compute_rir`` took. Its ray tracer is not seeded: the tail varies run to run."""
    import pyroomacoustics as pra

    # pyroomacoustics is z-up: (x, z, y) in its frame.
    room = pra.ShoeBox(
        [size[0], size[2], size[1]],
        fs=sample_rate,
        materials=pra.Material(alpha, 0.1),
        max_order=3,
        ray_tracing=True,
        air_absorption=True,
    )
    room.set_ray_tracing(receiver_radius=0.5, n_rays=10000, energy_thres=1e-7)
    room.add_source([source[0], source[2], source[1]])
    room.add_microphone([receiver[0], receiver[2], receiver[1]])
    t0 = time.perf_counter()
    room.compute_rir()
    return np.asarray(room.rir[0][0]), time.perf_counter() - t0
