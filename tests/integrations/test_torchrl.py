"""TorchRL on avsim: ``GymEnv("avsim/AudioGoal-v0")`` as TorchRL builds it, the batched env of
``avsim.integrations.torchrl``, and a collector + PPO loss trained for a few thousand frames."""

from __future__ import annotations

from typing import Any

import pytest

pytest.importorskip("torchrl")
import torch
from tensordict.nn import TensorDictModule
from torch import nn
from torchrl.envs import GymEnv
from torchrl.envs.utils import check_env_specs
from torchrl.modules import ProbabilisticActor, ValueOperator
from torchrl.objectives import ClipPPOLoss
from torchrl.objectives.value import GAE

import avsim  # noqa: F401  (registers the env ids)
from avsim.integrations.torchrl import make_env

try:  # TorchRL ≥ 0.11 names the single-process collector Collector
    from torchrl.collectors import Collector
except ImportError:
    from torchrl.collectors import SyncDataCollector as Collector


def test_gym_env_by_id_builds_and_rolls_out(small_env: dict[str, Any]) -> None:
    """TorchRL passes frameskip=1 to every env it makes; a frame_skip > 1 it applies itself."""
    env = GymEnv("avsim/AudioGoal-v0", **small_env)
    check_env_specs(env)
    rollout = env.rollout(25)
    assert rollout["next", "depth"].shape[-3:] == (16, 16, 1)
    skipping = GymEnv("avsim/AudioGoal-v0", frame_skip=2, **small_env)
    assert skipping.rollout(3)["next", "reward"].shape[-1] == 1
    env.close()
    skipping.close()


def test_batched_env_resets_finished_envs(small_env: dict[str, Any]) -> None:
    env = make_env(3, **small_env)
    assert env.batch_size == torch.Size([3])
    check_env_specs(env)
    rollout = env.rollout(45, break_when_any_done=False)
    assert rollout.batch_size == torch.Size([3, 45])
    assert rollout["next", "done"].any(), "max_steps=20 ends episodes within 45 steps"
    env.close()


class _Net(nn.Module):
    """Flattened depth and spectrogram → a small MLP."""

    def __init__(self, outputs: int) -> None:
        super().__init__()
        self.mlp = nn.Sequential(nn.LazyLinear(64), nn.Tanh(), nn.Linear(64, outputs))

    def forward(self, depth: torch.Tensor, spectrogram: torch.Tensor) -> torch.Tensor:
        return self.mlp(torch.cat([depth.flatten(-3), spectrogram.flatten(-3)], dim=-1))


@pytest.mark.usefixtures("one_torch_thread")
def test_collector_and_ppo_train_a_few_thousand_frames(small_env: dict[str, Any]) -> None:
    torch.manual_seed(0)
    env = make_env(4, **small_env)
    keys = ["depth", "spectrogram"]
    actor = ProbabilisticActor(
        TensorDictModule(_Net(4), in_keys=keys, out_keys=["logits"]),
        in_keys=["logits"],
        distribution_class=torch.distributions.Categorical,
        spec=env.action_spec,
        return_log_prob=True,
    )
    critic = ValueOperator(_Net(1), in_keys=keys)
    with torch.no_grad():
        env.rollout(2, actor)  # initialise the lazy layers
        critic(env.reset())
    loss = ClipPPOLoss(actor, critic, entropy_coeff=0.01)
    advantage = GAE(gamma=0.99, lmbda=0.95, value_network=critic)
    optimiser = torch.optim.Adam(loss.parameters(), lr=3e-4)
    before = [p.detach().clone() for p in loss.parameters()]
    collector = Collector(env, actor, frames_per_batch=512, total_frames=2048)
    frames = 0
    for batch in collector:
        frames += batch.numel()
        with torch.no_grad():
            advantage(batch)
        for minibatch in batch.reshape(-1).split(256):
            losses = loss(minibatch)
            total = losses["loss_objective"] + losses["loss_critic"] + losses["loss_entropy"]
            assert torch.isfinite(total)
            optimiser.zero_grad()
            total.backward()
            optimiser.step()
        collector.update_policy_weights_()
    collector.shutdown()
    assert frames >= 2048
    assert any(not torch.equal(a, b) for a, b in zip(before, loss.parameters(), strict=True))
