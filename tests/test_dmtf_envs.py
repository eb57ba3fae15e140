"""The env factory passes the contract's kwargs, offsets seeds by rank, and insists on SAME_STEP."""

import gymnasium
import pytest

import dmtf_fakes
from dmtf import config as C
from dmtf.envs import RANK_SEED_STRIDE, autoreset_mode_name, env_kwargs, make_vector_env, require_autoreset


def _cfg(*extra: str) -> C.Config:
    return C.apply_overrides(
        C.preset("cpu-default"), [f"env.id={dmtf_fakes.FAKE_ENV_ID}", "env.width=36", "env.height=36", *extra]
    )


def test_env_kwargs_follow_the_contract() -> None:
    cfg = _cfg("env.sensors=depth,rgb,spectrogram,pointgoal", "env.sample_rate=44100", "train.seed=5")
    kw = env_kwargs(cfg, rank=2, split="test", sounds="multiple", oracle_actions=True)
    assert kw == {
        "preset": "replica",
        "split": "test",
        "sounds": "multiple",
        "sensors": ("depth", "rgb", "spectrogram", "pointgoal"),
        "sample_rate": 44100,
        "width": 36,
        "height": 36,
        "seed": 5 + 2 * RANK_SEED_STRIDE,
        "oracle_actions": True,
        "autoreset_mode": "same_step",
        "max_steps": 150,  # cpu-default's; 0 (the env's default) is not passed
        "num_scenes": 2,
    }
    assert "max_steps" not in env_kwargs(C.apply_overrides(cfg, ["env.max_steps=0"]))


def test_make_vector_env_builds_the_requested_spaces() -> None:
    env = make_vector_env(_cfg("env.sample_rate=44100", "env.num_envs=3"))
    assert env.num_envs == 3 and autoreset_mode_name(env) == "same_step"
    assert env.single_observation_space["spectrogram"].shape == (65, 69, 2)
    assert env.single_observation_space["depth"].shape == (36, 36, 1)
    require_autoreset(env)
    env.close()


def test_autoreset_modes_next_step_accepted_disabled_refused() -> None:
    def make(mode):
        return gymnasium.make_vec(
            dmtf_fakes.FAKE_ENV_ID, num_envs=1, vectorization_mode="vector_entry_point", autoreset_mode=mode
        )

    assert require_autoreset(make(gymnasium.vector.AutoresetMode.NEXT_STEP)) == "next_step"
    with pytest.raises(RuntimeError, match="autoresets in 'disabled' mode; dmtf needs 'same_step'"):
        require_autoreset(make(gymnasium.vector.AutoresetMode.DISABLED))


def test_next_step_rollouts_mask_the_reset_transitions(tmp_path) -> None:
    import torch

    from dmtf.trainer import Trainer

    torch.set_num_threads(1)
    cfg = _cfg(
        "env.autoreset_mode=next_step",
        "env.num_envs=3",
        "ppo.num_minibatches=1",
        "ppo.num_steps=24",
        "train.progress=false",
        "train.eval_episodes=0",
        "model.d_model=32",
        "model.ff_dim=64",
        "model.hidden_size=32",
        "model.feature_size=32",
        f"train.out={tmp_path}",
        "train.total_steps=72",
    )
    trainer = Trainer(C.validate(cfg))
    assert trainer.autoreset == "next_step"
    trainer.run()
    st = trainer.storage
    done = ((st.terminated + st.truncated) > 0).float()
    assert done.sum() > 0
    # the step after an end only resets: invalid, zero reward, never itself an end
    assert torch.equal(st.valid[1:], 1.0 - done[:-1])
    assert (st.rewards[st.valid == 0] == 0).all() and (done[st.valid == 0] == 0).all()
    # the observation after the reset step starts an episode; the final observation does not
    assert torch.equal(st.masks[2:][st.valid[1:-1] == 0], torch.zeros(int((st.valid[1:-1] == 0).sum())))
    assert (st.masks[1:][done[:-1] > 0] == 1).all()
    # truncations bootstrap from the value stored at the final observation
    cut = (st.truncated[:-1] > 0) & (st.terminated[:-1] == 0)
    assert torch.equal(st.final_values[:-1][cut], st.values[1:][cut])


def test_evaluation_handles_next_step_envs() -> None:
    from dmtf.agents import OracleAgent
    from dmtf.evaluate import run_episodes, summarize

    env = make_vector_env(_cfg("env.autoreset_mode=next_step", "env.num_envs=2"), oracle_actions=True)
    rows, _ = run_episodes(env, OracleAgent(), 10, seed=3)
    summary = summarize(rows)
    assert (
        summary["success"]["n"] == 10 and summary["success"]["mean"] == 1.0 and summary["spl"]["mean"] == 1.0
    )
