"""avsim acoustics side by side with pyroomacoustics.

1. RT60 agreement: the same shoeboxes (5×3×4 m and 8×3×6 m, absorption 0.1/0.2/0.3/0.5, scattering
   0.1, air absorption) in avsim (`binaural_rir`, quality="accurate", left ear) and pyroomacoustics
   (`ShoeBox`, ISM order 3 + ray tracing), both measured with `pra.experimental.measure_rt60`
   (T30) broadband and on the 1 kHz octave band, against Eyring's formula.
2. Cost: pyroomacoustics' time per RIR (one source–receiver pair) vs avsim's time to trace one
   source to every receiver of a 150 m² floor at 0.5 m spacing, plus binaural synthesis per
   (receiver, heading).
3. Fidelity vs rays: RT60 and direct-to-reverberant ratio (1 kHz) against a 50 000-ray reference.

Run: `python benchmarks/acoustics_vs_pyroomacoustics.py` (≈ 2–3 min on 2 cores).
"""

import sys
import time
from pathlib import Path

import numpy as np
import pyroomacoustics as pra
from scipy.signal import butter, sosfiltfilt

import avsim
from avsim._native import _testing

# The reference room and Eyring's formula, shared with the test suite's check of the same shoeboxes.
sys.path.insert(0, str(Path(__file__).resolve().parents[1] / "tests" / "helpers"))
from reference_acoustics import eyring_rt60, pyroomacoustics_rir

SR = 16000


def band_1k(h):
    sos = butter(4, [707.0, 1414.0], btype="bandpass", fs=SR, output="sos")
    return sosfiltfilt(sos, h)


def rt60(h):
    return pra.experimental.measure_rt60(h, fs=SR, decay_db=30), pra.experimental.measure_rt60(
        band_1k(h), fs=SR, decay_db=30
    )


def rt60_table():
    print("## RT60 (T30, s): avsim accurate vs pyroomacoustics vs Eyring")
    print(
        "| room | α | Eyring | avsim broadband | pra broadband | avsim 1 kHz | pra 1 kHz "
        "| avsim s/RIR | pra s/RIR |"
    )
    print("|---|---|---|---|---|---|---|---|---|")
    for size in [(5.0, 3.0, 4.0), (8.0, 3.0, 6.0)]:
        source = (size[0] * 0.3, 1.4, size[2] * 0.35)
        receiver = (size[0] * 0.7, 1.25, size[2] * 0.6)
        for alpha in [0.1, 0.2, 0.3, 0.5]:
            scene = avsim.Scene.shoebox(size, [alpha])
            t0 = time.perf_counter()
            h = avsim.binaural_rir(scene, source, receiver, 30.0, sample_rate=SR, quality="accurate")[0]
            t_avsim = time.perf_counter() - t0
            hp, t_pra = pyroomacoustics_rir(size, alpha, source, receiver, SR)
            (ab, a1), (pb, p1) = rt60(h), rt60(hp)
            e = eyring_rt60(size, alpha)
            print(
                f"| {size[0]:g}×{size[1]:g}×{size[2]:g} | {alpha} | {e:.3f} | {ab:.3f} ({ab / e - 1:+.0%}) "
                f"| {pb:.3f} ({pb / e - 1:+.0%}) | {a1:.3f} ({a1 / e - 1:+.0%}) "
                f"| {p1:.3f} ({p1 / e - 1:+.0%}) "
                f"| {t_avsim:.2f} | {t_pra:.2f} |"
            )


def grid_150m2():
    return [(0.25 + 0.5 * i, 1.25, 0.25 + 0.5 * j) for i in range(25) for j in range(24)]


def cost_table():
    print("\n## One source → every receiver of a 150 m² floor (12.5 × 3 × 12 m, α = 0.2, 600 receivers)")
    scene = avsim.Scene.shoebox((12.5, 3.0, 12.0), [0.2])
    receivers = grid_150m2()
    print(
        "| quality | trace s (600 receivers) | synthesis ms per (receiver, heading) 16 kHz | 44.1 kHz "
        "| field MB | bytes/receiver |"
    )
    print("|---|---|---|---|---|---|")
    for quality in ["fast", "accurate"]:
        st = _testing.acoustic_field_stats(
            scene, (3.0, 1.25, 4.0), receivers, quality=quality, yaws=[0.0, 90.0]
        )
        st44 = _testing.acoustic_field_stats(
            scene, (3.0, 1.25, 4.0), receivers[:100], quality=quality, yaws=[0.0, 90.0], sample_rate=44100
        )
        print(
            f"| {quality} | {st['trace_s']:.3f} | {st['synth_s'] * 1e3:.3f} | {st44['synth_s'] * 1e3:.3f} "
            f"| {st['bytes'] / 1e6:.1f} | {st['bytes_per_receiver']} |"
        )
    _, t_pra = pyroomacoustics_rir((12.5, 3.0, 12.0), 0.2, (3.0, 1.25, 4.0), (9.0, 1.25, 8.0), SR)
    print(
        f"\npyroomacoustics, same room, one source–receiver pair: {t_pra:.2f} s per RIR "
        f"(600 receivers ≈ {600 * t_pra:.0f} s)"
    )


def fidelity_table():
    print("\n## Fidelity vs rays (fast preset otherwise; reference: 50 000 rays; 150 m² floor)")
    scene = avsim.Scene.shoebox((12.5, 3.0, 12.0), [0.2])
    receivers = grid_150m2()[::7]  # 86 receivers spread over the floor
    src = (3.0, 1.25, 4.0)
    kw = {"quality": "fast", "yaws": [0.0], "rt60_receivers": len(receivers)}
    ref = _testing.acoustic_field_stats(scene, src, receivers, num_rays=50000, **kw)
    print(
        f"Reference T30 (1 kHz) over {len(receivers)} receivers: mean {np.nanmean(ref['rt60_1khz']):.3f} s, "
        f"Eyring {eyring_rt60((12.5, 3.0, 12.0), 0.2):.3f} s\n"
    )
    print(
        "| rays | trace s (86 receivers) | mean abs T30 error | mean abs DRR error dB (1 kHz) "
        "| p95 DRR error dB |"
    )
    print("|---|---|---|---|---|")
    for rays in [250, 500, 1000, 2000, 5000, 20000]:
        st = _testing.acoustic_field_stats(scene, src, receivers, num_rays=rays, **kw)
        err = np.abs(st["drr_db"] - ref["drr_db"])
        rt_err = np.nanmean(np.abs(st["rt60_1khz"] / ref["rt60_1khz"] - 1))
        print(
            f"| {rays} | {st['trace_s']:.3f} | {rt_err:.1%} | {err.mean():.2f} "
            f"| {np.percentile(err, 95):.2f} |"
        )


if __name__ == "__main__":
    rt60_table()
    cost_table()
    fidelity_table()
