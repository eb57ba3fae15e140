"""GAE and the PPO loss against hand-computed numbers, the trainer's SAME_STEP rollout across a
truncation and a termination, and minibatches of whole stored-state sequences."""

import math

import numpy as np
import pytest
import torch

from dmtf.ppo import explained_variance, ppo_loss
from dmtf.rollout import Rollout, compute_gae

torch.set_num_threads(1)


def test_gae_matches_hand_computation_across_an_episode_boundary() -> None:
    gamma, lam = 0.9, 0.8
    # env 0's episode ends at t=1 (its t=2 belongs to the next episode); env 1 runs through.
    rewards = torch.tensor([[1.0, 0.0], [0.5, 1.0], [2.0, -1.0]])
    values = torch.tensor([[0.5, 1.0], [0.4, 0.8], [0.3, 0.6]])
    dones = torch.tensor([[0.0, 0.0], [1.0, 0.0], [0.0, 0.0]])
    next_value = torch.tensor([0.2, 0.7])
    adv, ret = compute_gae(
        rewards=rewards, values=values, dones=dones, next_value=next_value, gamma=gamma, gae_lambda=lam
    )
    a2 = 2.0 + gamma * 0.2 - 0.3
    a1 = 0.5 - 0.4  # the episode ended: no bootstrap, the trace is cut
    a0 = (1.0 + gamma * 0.4 - 0.5) + gamma * lam * a1
    b2 = -1.0 + gamma * 0.7 - 0.6
    b1 = (1.0 + gamma * 0.6 - 0.8) + gamma * lam * b2
    b0 = (0.0 + gamma * 0.8 - 1.0) + gamma * lam * b1
    expected = torch.tensor([[a0, b0], [a1, b1], [a2, b2]])
    assert torch.allclose(adv, expected, atol=1e-6)
    assert adv[0, 0].item() == pytest.approx(0.932)
    assert torch.allclose(ret, expected + values, atol=1e-6)


def test_gae_matches_a_plain_python_loop_on_random_data() -> None:
    rng = np.random.default_rng(0)
    steps, n, gamma, lam = 7, 3, 0.99, 0.95
    r, v = rng.normal(size=(steps, n)), rng.normal(size=(steps, n))
    done = (rng.random((steps, n)) < 0.3).astype(float)
    nv = rng.normal(size=n)
    expected = [[0.0] * n for _ in range(steps)]
    for i in range(n):
        running = 0.0
        for t in reversed(range(steps)):
            nxt = nv[i] if t == steps - 1 else v[t + 1][i]
            target = r[t][i] + (0.0 if done[t][i] else gamma * nxt)
            running = (target - v[t][i]) + (0.0 if done[t][i] else gamma * lam * running)
            expected[t][i] = running
    t = lambda a: torch.tensor(a, dtype=torch.float64)  # noqa: E731
    adv, _ = compute_gae(
        rewards=t(r), values=t(v), dones=t(done), next_value=t(nv), gamma=gamma, gae_lambda=lam
    )
    assert np.allclose(adv.numpy(), np.array(expected), atol=1e-10)


def test_trainer_rollout_bootstraps_truncation_and_cuts_termination_as_by_hand() -> None:
    """The one SAME_STEP path, end to end: a scripted env truncates env 0 and terminates env 1 at
    t=1; the trainer's rollout must hold γ·V(final obs) in env 0's reward there (not in env 1's), and
    its GAE must equal the hand computation."""
    from dmtf_fakes import scripted_trainer

    gamma, lam = 0.9, 0.8
    trainer, env, value_of = scripted_trainer(num_steps=3, gamma=gamma, gae_lambda=lam)
    trainer.collector.reset(seed=0)
    trainer.policy.eval()
    ro, _ = trainer.collector.collect(trainer.policy)
    v = ro.values
    v_final = value_of("final")  # V of env 0's last observation, computed by the trainer with its state
    assert ro.dones[:, 0].tolist() == [0.0, 1.0, 0.0] and ro.dones[:, 1].tolist() == [0.0, 1.0, 0.0]
    assert ro.episode_starts[:, 0].tolist() == [1.0, 0.0, 1.0]
    assert ro.rewards[1, 0].item() == pytest.approx(env.REWARD + gamma * v_final, abs=1e-5)
    assert ro.rewards[1, 1].item() == pytest.approx(env.REWARD, abs=1e-6)  # terminated: no bootstrap
    nv = torch.tensor([value_of("next", 0), value_of("next", 1)])
    adv, _ = compute_gae(
        rewards=ro.rewards, values=v, dones=ro.dones, next_value=nv, gamma=gamma, gae_lambda=lam
    )
    r = env.REWARD
    for i, bootstrap in ((0, gamma * v_final), (1, 0.0)):
        a2 = r + gamma * nv[i] - v[2, i]
        a1 = r + bootstrap - v[1, i]
        a0 = r + gamma * v[1, i] - v[0, i] + gamma * lam * a1
        assert adv[:, i].tolist() == pytest.approx([a0.item(), a1.item(), a2.item()], abs=1e-5)


def test_trainer_names_the_infos_a_learning_aid_needs_when_the_env_lacks_them() -> None:
    from dmtf_fakes import scripted_trainer

    trainer, _, _ = scripted_trainer(
        num_steps=2, gamma=0.9, gae_lambda=0.8, overrides=("aids.goal_head_coef=0.5", "train.total_steps=4")
    )
    with pytest.raises(KeyError, match=r"no infos \['goal_vector'\].*goal_info=True"):
        trainer.run()


def test_ppo_loss_matches_hand_computation() -> None:
    clip, vf, ent = 0.1, 0.5, 0.01
    old = [math.log(0.4), math.log(0.21)]
    new = [math.log(0.5), math.log(0.2)]
    adv = [1.0, -2.0]
    ratios = [0.5 / 0.4, 0.2 / 0.21]  # 1.25 (clipped to 1.1), 0.952 (inside the range)
    pg = [max(-adv[0] * ratios[0], -adv[0] * 1.1), max(-adv[1] * ratios[1], -adv[1] * ratios[1])]
    policy_loss = (pg[0] + pg[1]) / 2
    new_v, old_v, returns = [1.0, 0.0], [0.8, 0.3], [1.5, -0.5]
    v_clipped = [0.8 + 0.1, 0.3 - 0.1]
    v_terms = [max((new_v[i] - returns[i]) ** 2, (v_clipped[i] - returns[i]) ** 2) for i in range(2)]
    value_loss = 0.5 * (v_terms[0] + v_terms[1]) / 2  # 0.5·(0.36 + 0.49)/2
    entropy = [1.2, 1.0]
    expected = policy_loss + vf * value_loss - ent * (entropy[0] + entropy[1]) / 2
    kl = sum((ratios[i] - 1) - math.log(ratios[i]) for i in range(2)) / 2
    t = lambda a: torch.tensor(a, dtype=torch.float64)  # noqa: E731
    args = {
        "new_log_probs": t(new),
        "old_log_probs": t(old),
        "advantages": t(adv),
        "new_values": t(new_v),
        "old_values": t(old_v),
        "returns": t(returns),
        "entropy": t(entropy),
        "clip_coef": clip,
        "value_coef": vf,
        "entropy_coef": ent,
    }
    loss, stats = ppo_loss(**args, clip_value_loss=True)
    assert loss.item() == pytest.approx(expected, abs=1e-9)
    assert value_loss == pytest.approx(0.2125)
    assert stats["policy_loss"].item() == pytest.approx(policy_loss, abs=1e-9)
    assert stats["value_loss"].item() == pytest.approx(value_loss, abs=1e-9)
    assert stats["approx_kl"].item() == pytest.approx(kl, abs=1e-9)
    assert stats["clipfrac"].item() == pytest.approx(0.5)
    _, stats_u = ppo_loss(**args, clip_value_loss=False)
    assert stats_u["value_loss"].item() == pytest.approx(0.5 * (0.25 + 0.25) / 2)


def test_ppo_loss_gradient_is_zero_for_clipped_samples() -> None:
    new = torch.tensor([math.log(0.5)], requires_grad=True)  # ratio 1.25 > 1.1 with positive advantage
    loss, _ = ppo_loss(
        new_log_probs=new,
        old_log_probs=torch.tensor([math.log(0.4)]),
        advantages=torch.tensor([1.0]),
        new_values=torch.zeros(1),
        old_values=torch.zeros(1),
        returns=torch.zeros(1),
        entropy=torch.zeros(1),
        clip_coef=0.1,
        clip_value_loss=True,
        value_coef=0.5,
        entropy_coef=0.0,
    )
    loss.backward()
    assert new.grad.item() == 0.0


def test_explained_variance() -> None:
    returns = torch.tensor([1.0, 2.0, 3.0, 4.0])
    assert explained_variance(returns, returns) == pytest.approx(1.0)
    assert explained_variance(torch.full((4,), 2.5), returns) == pytest.approx(0.0)


def test_minibatches_hold_whole_sequences_from_their_stored_states() -> None:
    steps, n, length = 8, 3, 4
    ro = Rollout(
        num_steps=steps,
        num_envs=n,
        obs_shapes={"pointgoal": ((2,), torch.float32)},
        target_shapes={"goal_vector": ((2,), torch.float32)},
        hidden_size=1,
        device="cpu",
    )
    # Encode (step, env) in every field so that each sequence can be traced back.
    code = torch.arange(steps).view(steps, 1) * 10 + torch.arange(n).view(1, n)
    ro.actions[:] = code
    ro.hiddens[:] = code.unsqueeze(-1).float()
    ro.obs["pointgoal"][:] = code.unsqueeze(-1).float()
    ro.targets["goal_vector"][:] = code.unsqueeze(-1).float()
    adv = code.float()
    seen = []
    for batch in ro.minibatches(
        advantages=adv,
        returns=adv,
        sequence_length=length,
        num_minibatches=2,
        generator=torch.Generator().manual_seed(0),
    ):
        assert batch.actions.shape == (length, 3) and batch.obs["pointgoal"].shape == (length, 3, 2)
        assert torch.equal(batch.actions.float(), batch.advantages)
        assert torch.equal(batch.actions.float(), batch.targets["goal_vector"][..., 0])
        # each column: L consecutive steps of one env, starting at a multiple of L
        assert ((batch.actions[1:] - batch.actions[:-1]) == 10).all()
        assert (batch.actions[0] // 10 % length == 0).all()
        # hidden0 is the state stored before the sequence's first step
        assert torch.equal(batch.hidden0[0, :, 0], batch.actions[0].float())
        seen += batch.actions[0].tolist()
    assert sorted(seen) == sorted(code[::length].flatten().tolist())
