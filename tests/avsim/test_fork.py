"""Fork safety: avsim keeps working in a process forked after the parent has used it (the binding's
thread pool is rebuilt in the child), and nothing hangs. Each case runs in a fresh interpreter under
a timeout, so a hang fails the test instead of stalling the suite."""

from __future__ import annotations

import subprocess
import sys
import textwrap

import pytest

pytestmark = pytest.mark.skipif(sys.platform == "win32", reason="fork is POSIX only")

TIMEOUT_S = 120

PRELUDE = """
import os, sys
import gymnasium
import numpy as np
import avsim

SMALL = dict(width=8, height=8, num_scenes=1, sources_per_scene=2, max_steps=6)
parent = avsim.AudioGoalVectorEnv(2, **SMALL)
parent.reset(seed=0)
for _ in range(3):
    parent.step(np.array([1, 2]))  # the parent's pool has run: its threads will not be in a child
"""


def _run(body: str) -> str:
    code = textwrap.dedent(PRELUDE) + textwrap.dedent(body)
    try:
        done = subprocess.run(
            [sys.executable, "-c", code], capture_output=True, text=True, timeout=TIMEOUT_S, check=False
        )
    except subprocess.TimeoutExpired as e:
        pytest.fail(f"hung for {TIMEOUT_S} s after fork; output so far: {e.stdout!r} {e.stderr!r}")
    assert done.returncode == 0, done.stderr
    return done.stdout


def test_async_vector_env_under_fork_after_the_parent_stepped() -> None:
    out = _run(
        """
        make = lambda: gymnasium.make("avsim/AudioGoal-v0", **SMALL)
        forked = gymnasium.vector.AsyncVectorEnv([make, make], context="fork")
        local = gymnasium.vector.SyncVectorEnv([make, make])
        a, _ = forked.reset(seed=7)
        b, _ = local.reset(seed=7)
        rng = np.random.default_rng(0)
        for _ in range(12):
            actions = rng.integers(1, 4, size=2)
            a, ra, *_ = forked.step(actions)
            b, rb, *_ = local.step(actions)
            assert all(np.array_equal(a[k], b[k]) for k in a), "the forked envs see what local ones do"
            assert np.array_equal(ra, rb)
        forked.close()
        local.close()
        print("ok")
        """
    )
    assert out.strip() == "ok"


def test_an_env_inherited_through_os_fork_keeps_stepping() -> None:
    out = _run(
        """
        pid = os.fork()
        if pid == 0:
            try:
                for _ in range(5):
                    parent.step(np.array([2, 3]))
                child = avsim.AudioGoalVectorEnv(2, **SMALL)
                child.reset(seed=1)
                child.step(np.array([1, 1]))
            except BaseException as e:
                print("child failed:", e, file=sys.stderr)
                os._exit(1)
            os._exit(0)
        _, status = os.waitpid(pid, 0)
        assert os.waitstatus_to_exitcode(status) == 0, status
        parent.step(np.array([1, 1]))  # and the parent's pool is still its own
        print("ok")
        """
    )
    assert out.strip() == "ok"


def test_a_batch_of_one_forked_while_its_scene_is_prepared_in_the_background_keeps_stepping() -> None:
    # A batch of one prepares scenes on a background thread, which a forked child does not have:
    # the child computes on demand instead, and nothing waits for the missing thread.
    out = _run(
        """
        single = avsim.AudioGoalVectorEnv(1, **SMALL)
        single.reset(seed=2)  # starts the background preparation of its scene
        pid = os.fork()
        if pid == 0:
            try:
                for _ in range(8):
                    single.step(np.array([1]))
                fresh = avsim.AudioGoalVectorEnv(1, **{**SMALL, "num_scenes": 2})
                fresh.reset(seed=3)
                for _ in range(8):
                    fresh.step(np.array([2]))
            except BaseException as e:
                print("child failed:", e, file=sys.stderr)
                os._exit(1)
            os._exit(0)
        _, status = os.waitpid(pid, 0)
        assert os.waitstatus_to_exitcode(status) == 0, status
        single.step(np.array([1]))
        print("ok")
        """
    )
    assert out.strip() == "ok"
