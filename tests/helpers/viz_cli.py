"""Runs ``python -m avsim.viz`` as a user would, in a child process, for the viz tests."""

import subprocess
import sys


def run_viz(*args: str) -> subprocess.CompletedProcess:
    """``python -m avsim.viz ARGS``; fails the test (with its stderr) unless it exits 0."""
    result = subprocess.run(
        [sys.executable, "-m", "avsim.viz", *args], capture_output=True, text=True, check=False
    )
    assert result.returncode == 0, result.stderr
    return result
