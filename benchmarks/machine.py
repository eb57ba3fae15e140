"""The line every benchmark prints first: which machine it ran on and how busy it was.

Timings are only comparable on one machine (the development VM has been an Intel Xeon with AVX-512
on some days and an AMD EPYC with AVX2 on others), and only when nothing else runs.

    from machine import describe      # benchmarks run as scripts, so this folder is on sys.path
    print(describe())
"""

from __future__ import annotations

import os
import platform


def cpu_model() -> str:
    """The CPU's model name (``/proc/cpuinfo`` on Linux, else :func:`platform.processor`)."""
    try:
        with open("/proc/cpuinfo") as f:
            for line in f:
                if line.startswith("model name"):
                    return line.split(":", 1)[1].strip()
    except OSError:
        pass
    return platform.processor() or platform.machine()


def describe() -> str:
    """``machine: <CPU model>, <n> CPUs, load average <1 / 5 / 15 min>`` at the time of the call."""
    load = " / ".join(f"{x:.2f}" for x in os.getloadavg()) if hasattr(os, "getloadavg") else "unknown"
    return f"machine: {cpu_model()}, {os.cpu_count()} CPUs, load average {load}"
