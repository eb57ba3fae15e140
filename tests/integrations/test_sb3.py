"""Stable-Baselines3 on avsim through ``avsim.integrations.sb3``: SB3's env checker, ``VecCheckNan``,
the episode infos SB3 logs from, seeding, and PPO trained for a few thousand frames."""

from __future__ import annotations

from typing import Any

import gymnasium
import numpy as np
import pytest

pytest.importorskip("stable_baselines3")
import torch
from stable_baselines3 import PPO
from stable_baselines3.common.env_checker import check_env
from stable_baselines3.common.vec_env import VecCheckNan

import avsim
from avsim.integrations.sb3 import AvsimVecEnv, make_vec_env


def test_sb3_check_env_passes_on_the_registered_env(small_env: dict[str, Any]) -> None:
    env = gymnasium.make("avsim/AudioGoal-v0", **small_env)
    check_env(env, warn=True, skip_render_check=True)
    env.close()


def test_vec_env_steps_under_vec_check_nan_and_reports_ended_episodes(small_env: dict[str, Any]) -> None:
    venv = VecCheckNan(make_vec_env(3, **small_env), raise_exception=True)
    obs = venv.reset()
    assert set(obs) == {"depth", "spectrogram"} and obs["depth"].shape == (3, 16, 16, 1)
    ended = []
    rng = np.random.default_rng(0)
    for _ in range(45):
        obs, rewards, dones, infos = venv.step(rng.integers(0, 4, size=3))
        assert rewards.dtype == np.float32 and dones.shape == (3,)
        for i in np.flatnonzero(dones):
            info = infos[i]
            assert set(info["terminal_observation"]) == set(obs)
            assert info["terminal_observation"]["depth"].shape == (16, 16, 1)
            assert {"r", "l", "success", "spl"} <= set(info["episode"])
            assert info["is_success"] == info["episode"]["success"]
            assert info["TimeLimit.truncated"] == (info["episode"]["l"] == small_env["max_steps"])
            ended.append(info["episode"])
    assert ended, "max_steps=20 ends episodes within 45 steps"
    venv.close()


def test_observations_are_owned_and_seeding_is_reproducible(small_env: dict[str, Any]) -> None:
    venv = make_vec_env(2, **small_env)
    venv.seed(5)
    first = venv.reset()
    kept = {k: v.copy() for k, v in first.items()}
    venv.step(np.array([1, 2]))
    assert all(np.array_equal(first[k], kept[k]) for k in first), "the next step must not overwrite it"
    venv.seed(5)
    again = venv.reset()
    assert all(np.array_equal(again[k], kept[k]) for k in kept)
    venv.close()


def test_the_adapter_refuses_a_next_step_env_and_says_how_to_fix_it(small_env: dict[str, Any]) -> None:
    with pytest.raises(ValueError, match="same_step"):
        AvsimVecEnv(avsim.AudioGoalVectorEnv(1, **small_env))


@pytest.mark.usefixtures("one_torch_thread")
def test_ppo_trains_a_few_thousand_frames(small_env: dict[str, Any]) -> None:
    torch.manual_seed(0)
    venv = make_vec_env(4, **small_env)
    model = PPO(
        "MultiInputPolicy", venv, n_steps=128, batch_size=256, n_epochs=2, seed=0, device="cpu", verbose=0
    )
    before = [p.detach().clone() for p in model.policy.parameters()]
    model.learn(total_timesteps=2048)
    assert model.num_timesteps >= 2048
    assert len(model.ep_info_buffer) > 0, "ended episodes reached SB3's episode buffer"
    assert all(np.isfinite(e["r"]) for e in model.ep_info_buffer)
    assert any(not torch.equal(a, b) for a, b in zip(before, model.policy.parameters(), strict=True))
    venv.close()
