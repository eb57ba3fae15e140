"""The batch contract reaches Python from the native table alone: a field added to the Rust table
(here the test-only ``test_probe`` info, turned on by a hidden config flag) shows up in the vector
env's infos and ``final_info``, and in the single env's info, with no Python edit; and the hidden
hooks live in ``_native._testing`` only."""

from __future__ import annotations

import ast
from pathlib import Path
from typing import Any

import numpy as np
import pytest
from gymnasium.vector import AutoresetMode, SyncVectorEnv

import avsim
from avsim import _native
from avsim._native import _testing
from same_tree import assert_same_tree

TINY: dict[str, Any] = {
    "width": 8,
    "height": 8,
    "num_scenes": 1,
    "sources_per_scene": 2,
    "max_steps": 6,
    "oracle_actions": True,
    "goal_info": True,
}


def _same(a: Any, b: Any) -> None:
    assert_same_tree(a, b, exact=True)


@pytest.mark.parametrize("mode", [AutoresetMode.NEXT_STEP, AutoresetMode.SAME_STEP])
def test_a_field_added_to_the_native_table_reaches_every_python_surface(mode: AutoresetMode) -> None:
    config = {**TINY, "test_probe": True}
    ours = avsim.AudioGoalVectorEnv(2, autoreset_mode=mode, copy=True, **config)
    reference = SyncVectorEnv([lambda: avsim.AudioGoalEnv(**config) for _ in range(2)], autoreset_mode=mode)
    assert [f["name"] for f in ours.field_specs].count("test_probe") == 1
    _, info_a = ours.reset(seed=3)
    _, info_b = reference.reset(seed=3)
    _same(info_a, info_b)
    assert info_a["test_probe"].dtype == np.int64 and np.all(info_a["test_probe"] == 0)
    ended = 0
    turn_left = np.full(2, avsim.ACTION_NAMES.index("TURN_LEFT"))  # episodes end by truncation
    for _ in range(14):
        out_a = ours.step(turn_left)
        out_b = reference.step(turn_left)
        for a, b in zip(out_a, out_b, strict=True):
            _same(a, b)
        info_a, info_b = out_a[4], out_b[4]
        if mode == AutoresetMode.SAME_STEP and "final_info" in info_a:
            done = info_a["_final_info"]
            assert np.all(info_a["final_info"]["test_probe"][done] == TINY["max_steps"])
            ended += int(done.sum())
    if mode == AutoresetMode.SAME_STEP:
        assert ended > 0
    ours.close()
    reference.close()


def test_without_its_flag_the_field_is_absent() -> None:
    env = avsim.AudioGoalVectorEnv(1, **TINY)
    _, infos = env.reset(seed=0)
    assert "test_probe" not in infos and all(f["key"] != "test_probe" for f in env.field_specs)
    env.close()


def test_the_observation_space_and_infos_follow_the_field_specs() -> None:
    env = avsim.AudioGoalVectorEnv(2, task="audiopointgoal", autoreset_mode="same_step", **TINY)
    specs = env.field_specs
    observations = {f["key"] for f in specs if f["role"] == "observation" and not f["final"]}
    assert set(env.single_observation_space.spaces) == observations == {"depth", "spectrogram", "pointgoal"}
    for f in specs:
        assert tuple(env._native.buffers[f["name"]].shape) == (2, *f["shape"]), f["name"]
        if f["final"]:
            assert f["name"] == "final_" + f["key"]
    _, infos = env.reset(seed=0)
    assert {k for k in infos if not k.startswith("_")} == {
        f["key"] for f in specs if f["role"] == "info" and not f["final"]
    }
    assert env.single_action_space.n == len(avsim.ACTION_NAMES) == 4
    env.close()


def test_hidden_hooks_live_in_the_testing_submodule_only() -> None:
    assert not [name for name in avsim.__all__ if name.startswith("_") and name != "__version__"]
    assert "_testing" not in _native.__all__
    hooks = {name for name in dir(_testing) if not name.startswith("_")}
    assert {"cast_rays", "box_apartment_arrays", "acoustic_field_stats", "step_audio", "goal_rirs"} <= hooks
    assert [name for name in dir(_native) if name.startswith("_") and not name.startswith("__")] == [
        "_testing"
    ]
    stubs = ast.parse((Path(avsim.__file__).parent / "_native.pyi").read_text())
    stubbed = next(n for n in stubs.body if isinstance(n, ast.ClassDef) and n.name == "_testing")
    assert {m.name for m in stubbed.body if isinstance(m, ast.FunctionDef)} == hooks
