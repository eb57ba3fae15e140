"""The env factory passes the contract's kwargs, offsets seeds by rank, and insists on SAME_STEP."""

import gymnasium
import pytest

import dmtf_fakes
from dmtf import config as C
from dmtf.envs import RANK_SEED_STRIDE, autoreset_mode_name, env_kwargs, make_vector_env, require_same_step


def _cfg(*extra: str) -> C.Config:
    return C.apply_overrides(C.preset("cpu-default"), [f"env.id={dmtf_fakes.FAKE_ENV_ID}", "env.width=36",
                                                       "env.height=36", *extra])


def test_env_kwargs_follow_the_contract() -> None:
    cfg = _cfg("env.sensors=depth,rgb,spectrogram,pointgoal", "env.sample_rate=44100", "train.seed=5")
    kw = env_kwargs(cfg, rank=2, split="test", sounds="multiple", oracle_actions=True)
    assert kw == {"preset": "replica", "split": "test", "sounds": "multiple",
                  "sensors": ("depth", "rgb", "spectrogram", "pointgoal"), "sample_rate": 44100, "width": 36,
                  "height": 36, "seed": 5 + 2 * RANK_SEED_STRIDE, "oracle_actions": True,
                  "autoreset_mode": "same_step"}


def test_make_vector_env_builds_the_requested_spaces() -> None:
    env = make_vector_env(_cfg("env.sample_rate=44100", "env.num_envs=3"))
    assert env.num_envs == 3 and autoreset_mode_name(env) == "same_step"
    assert env.single_observation_space["spectrogram"].shape == (65, 69, 2)
    assert env.single_observation_space["depth"].shape == (36, 36, 1)
    require_same_step(env)
    env.close()


def test_next_step_envs_are_refused_with_a_clear_error() -> None:
    env = gymnasium.make_vec(dmtf_fakes.FAKE_ENV_ID, num_envs=1, vectorization_mode="vector_entry_point",
                             autoreset_mode=gymnasium.vector.AutoresetMode.NEXT_STEP)
    assert autoreset_mode_name(env) == "next_step"
    with pytest.raises(RuntimeError, match="autoresets in 'next_step' mode; dmtf needs 'same_step'"):
        require_same_step(env)
