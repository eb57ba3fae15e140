"""The env factory passes the contract's kwargs, offsets seeds by rank, and insists on SAME_STEP."""

import os

import gymnasium
import pytest

import avsim
import dmtf_fakes
from dmtf import config as C
from dmtf.envs import RANK_SEED_STRIDE, env_kwargs, make_vector_env, require_same_step


def _cfg(*extra: str) -> C.Config:
    return C.apply_overrides(
        C.preset("cpu-default"), [f"env.id={dmtf_fakes.FAKE_ENV_ID}", "env.width=36", "env.height=36", *extra]
    )


def test_env_kwargs_follow_the_contract() -> None:
    cfg = _cfg("env.sensors=depth,rgb,spectrogram,pointgoal", "env.sample_rate=44100", "train.seed=5")
    kw = env_kwargs(cfg, rank=2, split="test", sounds="multiple", extra={"oracle_actions": True})
    assert kw == {
        "preset": "replica",
        "split": "test",
        "sounds": "multiple",
        "sensors": ["depth", "rgb", "spectrogram", "pointgoal"],
        "sample_rate": 44100,
        "width": 36,
        "height": 36,
        "seed": 5 + 2 * RANK_SEED_STRIDE,
        "oracle_actions": True,
        "autoreset_mode": "same_step",
        "max_steps": 150,  # cpu-default's; 0 (the env's default) is not passed
        "benchmark": "replica",
        "success_distance_m": 0.0,  # cpu-default's: STOP on the goal node
        "cache_dir": os.path.expanduser("~/.cache/avsim"),  # cpu-default's, "~" expanded
    }
    assert "max_steps" not in env_kwargs(C.apply_overrides(cfg, ["env.max_steps=0"]))
    assert "cache_dir" not in env_kwargs(C.apply_overrides(cfg, ["env.cache_dir="]))
    assert env_kwargs(cfg, extra={"goal_info": True})["goal_info"] is True


def test_make_vector_env_builds_the_requested_spaces() -> None:
    env = make_vector_env(_cfg("env.sample_rate=44100", "env.num_envs=3"))
    assert env.num_envs == 3 and env.autoreset_mode == gymnasium.vector.AutoresetMode.SAME_STEP
    assert env.single_observation_space["spectrogram"].shape == (65, 69, 2)
    assert env.single_observation_space["depth"].shape == (36, 36, 1)
    require_same_step(env)
    env.close()


def test_only_same_step_autoreset_is_accepted() -> None:
    env = avsim.AudioGoalVectorEnv(1, width=16, height=16, num_scenes=1, sources_per_scene=1)  # NEXT_STEP
    with pytest.raises(RuntimeError, match="autoresets in 'nextstep' mode; dmtf needs Gymnasium's SAME_STEP"):
        require_same_step(env)
    env.close()


def test_evaluation_counts_oracle_episodes_in_same_step_envs() -> None:
    from dmtf.agents import OracleAgent
    from dmtf.evaluate import run_episodes, summarize

    env = make_vector_env(_cfg("env.num_envs=2"), extra={"oracle_actions": True})
    rows, _ = run_episodes(env, OracleAgent(), 10, seed=3)
    summary = summarize(rows)
    assert (
        summary["success"]["n"] == 10 and summary["success"]["mean"] == 1.0 and summary["spl"]["mean"] == 1.0
    )
