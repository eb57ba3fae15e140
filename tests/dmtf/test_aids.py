"""The optional learning aids: auxiliary losses run forward/backward and vanish at weight 0, the
exact matching agrees with scipy's Hungarian solver, and the curriculum widens only on its threshold."""

import dataclasses
import itertools

import numpy as np
import pytest
import torch
from scipy.optimize import linear_sum_assignment

import dmtf_fakes
from dmtf import config as C
from dmtf.auxiliary import direction_sector, goal_targets, min_cost_assignment, set_targets
from dmtf.config import AidsConfig, ModelConfig, PPOConfig
from dmtf.curriculum import DistanceCurriculum
from dmtf.models import ObsSpec, build_policy
from dmtf.ppo import minibatch_loss
from dmtf.rollout import Minibatch

torch.set_num_threads(1)

SPEC = ObsSpec(("depth", "spectrogram"), 32, 32, 65, 26)


def _batch(hidden_size: int, steps: int = 4, n: int = 3) -> Minibatch:
    g = torch.Generator().manual_seed(0)
    return Minibatch(
        obs={
            "depth": torch.rand(steps, n, 32, 32, 1, generator=g),
            "spectrogram": torch.rand(steps, n, 65, 26, 2, generator=g),
        },
        episode_starts=torch.tensor([[1.0] * n] + [[0.0] * n] * (steps - 1)),
        hidden0=torch.zeros(1, n, hidden_size),
        actions=torch.randint(0, 4, (steps, n), generator=g),
        log_probs=torch.full((steps, n), -1.4),
        values=torch.randn(steps, n, generator=g),
        advantages=torch.randn(steps, n, generator=g),
        returns=torch.randn(steps, n, generator=g),
        targets={
            "goal_vector": torch.stack(
                [torch.rand(steps, n, generator=g) * 5, (torch.rand(steps, n, generator=g) - 0.5) * 6], -1
            ),
            "oracle_action": torch.randint(0, 4, (steps, n), generator=g),
        },
    )


@pytest.mark.parametrize("aid", ["goal_head_coef", "set_matching_coef"])
def test_each_auxiliary_loss_runs_backward_and_equals_the_plain_loss_at_weight_zero(
    aid: str, small_model: ModelConfig
) -> None:
    torch.manual_seed(0)
    plain = build_policy("dmtf", SPEC, small_model, num_actions=4)
    aided = build_policy("dmtf", SPEC, small_model, AidsConfig(**{aid: 1.0}), num_actions=4)
    assert len(aided.aux_heads) == 1 and len(plain.aux_heads) == 0
    aided.load_state_dict(plain.state_dict(), strict=False)  # same policy weights, plus a head
    batch, ppo = _batch(small_model.hidden_size), PPOConfig(normalize_advantages=True)
    base, _ = minibatch_loss(plain, batch, cfg=ppo, aids=AidsConfig(), clip_coef=0.1, amp_mode="off")
    zero, stats = minibatch_loss(
        aided, batch, cfg=ppo, aids=AidsConfig(**{aid: 0.0}), clip_coef=0.1, amp_mode="off"
    )
    assert zero.item() == pytest.approx(base.item(), abs=1e-6)
    name = "goal_loss" if aid == "goal_head_coef" else "set_loss"
    assert stats[name].item() > 0
    weighted, _ = minibatch_loss(
        aided, batch, cfg=ppo, aids=AidsConfig(**{aid: 0.5}), clip_coef=0.1, amp_mode="off"
    )
    assert weighted.item() == pytest.approx(base.item() + 0.5 * stats[name].item(), abs=1e-5)
    weighted.backward()
    head = next(iter(aided.aux_heads.values()))
    assert head.weight.grad is not None and head.weight.grad.abs().sum() > 0
    assert all(torch.isfinite(p.grad).all() for p in aided.parameters() if p.grad is not None)


def test_set_matching_needs_a_policy_with_queries(small_model: ModelConfig) -> None:
    with pytest.raises(ValueError, match="set_matching_coef needs a DMTF variant"):
        build_policy("av-nav", SPEC, small_model, AidsConfig(set_matching_coef=1.0), num_actions=4)


@pytest.mark.parametrize("queries,targets", [(4, 2), (3, 3), (1, 2), (2, 4)])
def test_min_cost_assignment_equals_scipys_hungarian_solution(queries: int, targets: int) -> None:
    cost = torch.rand(200, queries, targets, generator=torch.Generator().manual_seed(queries * 10 + targets))
    matched = min_cost_assignment(cost)
    for b in range(cost.shape[0]):
        rows, cols = linear_sum_assignment(cost[b].numpy())
        ours = sum(cost[b, q, k].item() for q, k in enumerate(matched[b].tolist()) if k >= 0)
        assert ours == pytest.approx(cost[b].numpy()[rows, cols].sum(), abs=1e-6)
        used = [k for k in matched[b].tolist() if k >= 0]
        assert len(used) == len(set(used)) == min(queries, targets)


def test_targets_encode_distance_and_direction() -> None:
    goal = torch.tensor([[0.0, 0.0], [2.0, np.pi / 2], [1.0, -np.pi], [1.0, -np.pi / 4 - 0.1]])
    expected = torch.tensor(
        [[0.0, 1.0, 0.0], [np.log(3.0), 0.0, 1.0], [np.log(2.0), -1.0, 0.0]], dtype=torch.float32
    )
    assert torch.allclose(goal_targets(goal)[:3], expected, atol=1e-6)
    assert direction_sector(goal[:, 1]).tolist() == [0, 2, 4, 7]
    assert set_targets(torch.tensor([1, 2, 0, 3]), goal, 4).tolist() == [[1, 4], [2, 6], [0, 8], [3, 11]]


class _RangeEnv:
    def __init__(self) -> None:
        self.calls: list[tuple[float, ...]] = []

    def set_distance_range(self, *args: float) -> None:
        self.calls.append(args)


def test_curriculum_widens_only_when_its_threshold_is_met() -> None:
    cur = DistanceCurriculum([2.0, 4.0], min_m=1.0, threshold=0.5, window=4)
    env = _RangeEnv()
    cur.apply(env)
    assert env.calls == [(1.0, 2.0)]
    for success in (1, 0, 0, 0, 1, 0, 0, 0):  # never 2 successes in the last 4 episodes
        assert not cur.record(success, started_in_stage=0)
    assert not cur.record(1, started_in_stage=0)  # last four 0, 0, 0, 1: 0.25
    assert cur.stage == 0 and cur.distance_range == (1.0, 2.0)
    assert cur.record(1, started_in_stage=0)  # last four 0, 0, 1, 1: 0.5 meets the threshold
    assert cur.stage == 1 and cur.distance_range == (1.0, 4.0)
    # episodes that began in the previous stage do not count toward this one
    for _ in range(10):
        assert not cur.record(1, started_in_stage=0)
    assert cur.stage == 1
    for _ in range(3):
        assert not cur.record(1, started_in_stage=1)
    assert cur.record(1, started_in_stage=1) and cur.finished and cur.distance_range is None
    cur.apply(env)
    assert env.calls[-1] == ()  # no range: the env's own distribution
    assert not cur.record(1, started_in_stage=2)


def test_curriculum_state_round_trips_and_bad_stages_are_refused() -> None:
    cur = DistanceCurriculum([2.0, 4.0], min_m=1.0, threshold=0.5, window=4)
    for s in (1, 1, 1, 1, 0, 1):
        cur.record(s, cur.stage)
    again = DistanceCurriculum([2.0, 4.0], min_m=1.0, threshold=0.5, window=4)
    again.load_state_dict(cur.state_dict())
    assert again.stage == cur.stage == 1 and again.state_dict() == cur.state_dict()
    with pytest.raises(ValueError, match="must increase"):
        DistanceCurriculum([4.0, 2.0], min_m=1.0, threshold=0.5, window=4)


def test_trainer_moves_the_env_through_the_curriculum(tmp_path, fake_env_id: str) -> None:
    cfg = C.apply_overrides(
        C.preset("cpu-default"),
        [
            f"env.id={fake_env_id}",
            "env.sensors=pointgoal",
            "env.num_envs=4",
            "ppo.num_steps=16",
            "ppo.num_minibatches=1",
            "aids.curriculum=0.5,1.0",
            "aids.curriculum_min_m=0.5",
            "aids.curriculum_threshold=0.01",  # any success advances: this tests the plumbing
            "aids.curriculum_window=1",
            "aids.goal_head_coef=0.1",
            "train.total_steps=2048",
            "train.progress=false",
            "train.torch_threads=1",
            "train.eval_episodes=0",
            f"train.out={tmp_path}",
        ],
    )
    from dmtf.trainer import Trainer

    trainer = Trainer(C.validate(cfg))
    env = trainer.env.unwrapped
    summary = trainer.run()
    assert summary["curriculum_stage"] == 2 and env.distance_range is None
    assert "goal_loss" in summary["losses"]
    # resuming restores the stage
    resumed = Trainer(C.validate(dataclasses.replace(cfg)), resume=True)
    assert resumed.curriculum.stage == 2
    resumed.env.close()


def test_fake_env_range_bounds_episodes() -> None:
    env = dmtf_fakes.FakeAudioGoalVectorEnv(num_envs=8, sensors=("pointgoal",), grid=5, seed=0)
    env.set_distance_range(0.5, 0.5)
    obs, _ = env.reset(seed=1)
    assert np.allclose(obs["pointgoal"][:, 0], 0.5)
    for combo in itertools.islice(itertools.product(range(4), repeat=8), 3):
        env.step(np.array(combo))
