"""dmtf on the real avsim env: every variant's forward/backward on real observations, the baselines'
metrics, and a short training run on a tiny scene that improves its return."""

import numpy as np
import pytest
import torch

from dmtf import config as C
from dmtf.agents import OracleAgent, PolicyAgent, RandomAgent, obs_to_torch
from dmtf.envs import make_vector_env
from dmtf.evaluate import run_episodes, summarize
from dmtf.models import VARIANTS, WAYPOINT_VARIANTS, ObsSpec, build_policy
from dmtf.trainer import Trainer

avsim = pytest.importorskip("avsim", reason="the avsim native module is not built (maturin develop)")
torch.set_num_threads(1)

# One scene, small images (36 px is the smallest the AV-Nav visual CNN takes), short episodes.
TINY_REAL = [
    "env.width=36",
    "env.height=36",
    "env.num_scenes=1",
    "env.max_steps=30",
    "model.hidden_size=64",
    "model.feature_size=64",
    "model.d_model=32",
    "model.ff_dim=64",
    "train.progress=false",
    "train.torch_threads=1",
    "train.eval_episodes=0",
    # Plain PPO, four epochs, rollouts in turn: the expectations below were measured so (and the
    # curriculum would train on shorter episodes than the ones measured before and after).
    "aids.goal_head_coef=0",
    "aids.curriculum=",
    "ppo.epochs=4",
    "train.overlap_rollout=false",
]


def _cfg(*extra: str) -> C.Config:
    return C.validate(C.apply_overrides(C.preset("cpu-default"), [*TINY_REAL, *extra]))


@pytest.mark.parametrize("sample_rate,frames", [(16000, 26), (44100, 69)])
def test_every_variant_runs_on_real_observations(sample_rate: int, frames: int) -> None:
    cfg = _cfg(f"env.sample_rate={sample_rate}", "env.num_envs=2")
    env = make_vector_env(cfg)
    obs, _ = env.reset(seed=3)
    steps = [obs_to_torch(obs, torch.device("cpu"))]
    for _ in range(2):
        obs, *_ = env.step(np.array([2, 1]))  # turn left, move forward
        steps.append(obs_to_torch(obs, torch.device("cpu")))
    spec = ObsSpec.from_space(env.single_observation_space)
    env.close()
    assert steps[0]["spectrogram"].shape == (2, 65, frames, 2) and spec.spec_time == frames
    batch = {k: torch.stack([s[k] for s in steps]) for k in steps[0]}  # (3, 2, ...)
    starts = torch.tensor([[1.0, 1.0], [0.0, 0.0], [0.0, 0.0]])
    actions = torch.tensor([[1, 2], [2, 1], [3, 0]])
    for variant in (v for v in VARIANTS if v not in WAYPOINT_VARIANTS):  # on the waypoint env: test_avwan.py
        torch.manual_seed(0)
        policy = build_policy(variant, spec, cfg.model, num_actions=int(env.single_action_space.n))
        log_probs, values, entropy, *_ = policy.evaluate_actions(
            batch, policy.initial_hidden(2), starts, actions
        )
        assert log_probs.shape == values.shape == (3, 2), variant
        assert torch.isfinite(log_probs).all() and torch.isfinite(values).all(), variant
        (values.pow(2).mean() - log_probs.mean() - 0.01 * entropy.mean()).backward()
        grads = [p.grad for p in policy.parameters() if p.requires_grad]
        assert all(g is not None and torch.isfinite(g).all() for g in grads), variant
        assert sum(float(g.abs().sum()) for g in grads) > 0, variant


def test_oracle_is_perfect_and_random_is_poor_on_the_real_env() -> None:
    cfg = _cfg("env.num_envs=4", "env.max_steps=500")
    env = make_vector_env(cfg, split="val", extra={"oracle_actions": True})
    oracle = summarize(run_episodes(env, OracleAgent(), 8, seed=1)[0])
    random_ = summarize(run_episodes(env, RandomAgent(seed=2), 16, seed=1)[0])
    env.close()
    assert oracle["success"]["mean"] == 1.0 and oracle["success"]["n"] == 8
    assert oracle["spl"]["mean"] == pytest.approx(1.0) and oracle["sna"]["mean"] == pytest.approx(1.0)
    assert oracle["distance_to_goal"]["mean"] < 1.0
    # ss_baselines' random agent wanders and stops only where a STOP succeeds
    assert random_["spl"]["mean"] < 0.25 and random_["l"]["mean"] > oracle["l"]["mean"]
    assert random_["success"]["mean"] < 1.0


@pytest.mark.slow
def test_short_training_run_on_a_tiny_real_scene_improves_return(tmp_path) -> None:
    # AudioPointGoal: the point goal (distance, angle) makes the task learnable in 32k frames.
    cfg = _cfg(
        "env.id=avsim/AudioPointGoal-v0",
        "env.sensors=depth,pointgoal",
        "model.variant=av-nav",
        "env.num_envs=16",
        "ppo.num_steps=64",
        "ppo.num_minibatches=4",
        "ppo.sequence_length=0",
        "ppo.lr=5e-4",
        "ppo.normalize_advantages=true",
        "ppo.entropy_coef=0.02",
        "ppo.linear_lr_decay=false",
        "ppo.linear_clip_decay=false",
        f"train.out={tmp_path}",
        "train.total_steps=32768",
    )
    trainer = Trainer(cfg)
    env = make_vector_env(cfg, split="train", num_envs=8)

    def sampled_return() -> dict:  # sampled actions: the untrained policy acts near-uniformly at random
        agent = PolicyAgent(trainer.policy, torch.device("cpu"), deterministic=False)
        return summarize(run_episodes(env, agent, 64, seed=11)[0])

    before = sampled_return()
    summary = trainer.run()
    after = sampled_return()
    env.close()
    assert summary["step"] == 32768 and np.isfinite(summary["losses"]["loss"])
    # Untrained: stops after ~3 steps with return ≈ 0 (the goal is ~10 m away). Trained (measured: return
    # ≈ 0.3 and ~7 steps per episode after 32k frames): it stops less and walks toward the goal.
    assert after["l"]["mean"] > before["l"]["mean"] + 2.0, (before["l"], after["l"])
    assert after["r"]["mean"] > before["r"]["mean"] + 0.15, (before["r"], after["r"])


@pytest.mark.parametrize("overlap", [False, True])
def test_the_same_seed_trains_to_the_same_losses_and_weights(tmp_path, overlap: bool) -> None:
    """CPU training is deterministic: env, action sampling and minibatch order all come from the seed
    (with the overlapped rollout too: the collector thread is the only one drawing actions)."""

    def train(out: str, seed: int = 0) -> tuple[dict, dict]:
        cfg = _cfg(
            f"train.seed={seed}",
            "env.num_envs=4",
            "ppo.num_steps=16",
            "ppo.sequence_length=8",
            "aids.goal_head_coef=0.5",  # the aids' ground truth and curriculum are part of the run
            "aids.curriculum=2,4",
            f"train.overlap_rollout={str(overlap).lower()}",
            "train.total_steps=256",
            f"train.out={tmp_path / out}",
        )
        trainer = Trainer(cfg)
        summary = trainer.run()
        return summary["losses"], {k: v.clone() for k, v in trainer.policy.state_dict().items()}

    (losses_a, weights_a), (losses_b, weights_b) = train("a"), train("b")
    assert losses_a == losses_b
    assert weights_a.keys() == weights_b.keys()
    assert all(torch.equal(weights_a[k], weights_b[k]) for k in weights_a)
    assert train("c", seed=7)[0] != losses_a  # and the seed matters


def test_only_the_trainers_envs_hear_the_sounds_coloured(tmp_path) -> None:
    cfg = _cfg("env.num_envs=2", f"train.out={tmp_path}", "train.augment_level_db=20")
    trainer = Trainer(cfg)
    coloured, _ = trainer.env.reset(seed=5)
    trainer.env.close()
    plain, again = (make_vector_env(cfg).reset(seed=5)[0] for _ in range(2))  # as evaluations build envs
    np.testing.assert_array_equal(plain["spectrogram"], again["spectrogram"])
    np.testing.assert_array_equal(coloured["depth"], plain["depth"])  # the same episodes
    # Each env's sound at its own level: the spectrogram moves, by a different amount per env.
    change = np.abs(coloured["spectrogram"] - plain["spectrogram"]).reshape(2, -1).max(axis=1)
    assert (change > 1e-3).all() and abs(change[0] - change[1]) > 1e-4, change
