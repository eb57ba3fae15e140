"""GAE and the PPO loss against hand-computed numbers; minibatches keep whole env sequences."""

import math

import numpy as np
import pytest
import torch
from gymnasium import spaces

import dmtf_fakes  # noqa: F401  (puts dmtf on sys.path when not installed)
from dmtf.ppo import explained_variance, ppo_loss
from dmtf.rollout import RolloutStorage, compute_gae

torch.set_num_threads(1)


def test_gae_matches_hand_computation_with_terminated_and_truncated() -> None:
    gamma, lam = 0.9, 0.8
    # env 0 terminates at t=1; env 1 is truncated at t=1 (bootstraps V_final = 0.9);
    # env 2 both terminates and is truncated at t=1 (terminated wins: V_final = 5 is ignored).
    rewards = torch.tensor([[1.0, 0.0, 0.0], [0.5, 1.0, 1.0], [2.0, -1.0, 0.0]])
    values = torch.tensor([[0.5, 1.0, 0.0], [0.4, 0.8, 0.0], [0.3, 0.6, 0.0]])
    terminated = torch.tensor([[0.0, 0.0, 0.0], [1.0, 0.0, 1.0], [0.0, 0.0, 0.0]])
    truncated = torch.tensor([[0.0, 0.0, 0.0], [0.0, 1.0, 1.0], [0.0, 0.0, 0.0]])
    final_values = torch.tensor([[0.0, 0.0, 0.0], [0.0, 0.9, 5.0], [0.0, 0.0, 0.0]])
    next_value = torch.tensor([0.2, 0.7, 0.0])
    adv, ret = compute_gae(rewards, values, terminated, truncated, final_values, next_value, gamma, lam)
    # env 0 by hand
    a2 = 2.0 + gamma * 0.2 - 0.3                      # 1.88
    a1 = 0.5 - 0.4                                     # terminated: no bootstrap, trace cut
    a0 = (1.0 + gamma * 0.4 - 0.5) + gamma * lam * a1  # 0.932
    # env 1 by hand
    b2 = -1.0 + gamma * 0.7 - 0.6                      # -0.97
    b1 = 1.0 + gamma * 0.9 - 0.8                       # truncated: bootstrap V(final_obs), trace cut
    b0 = (0.0 + gamma * 0.8 - 1.0) + gamma * lam * b1  # 0.4472
    # env 2 by hand
    c1 = 1.0
    c0 = 0.0 + gamma * lam * c1
    expected = torch.tensor([[a0, b0, c0], [a1, b1, c1], [a2, b2, 0.0]])
    assert torch.allclose(adv, expected, atol=1e-6)
    assert adv[0, 0].item() == pytest.approx(0.932) and adv[0, 1].item() == pytest.approx(0.4472)
    assert torch.allclose(ret, expected + values, atol=1e-6)


def test_gae_matches_a_plain_python_loop_on_random_data() -> None:
    rng = np.random.default_rng(0)
    steps, n, gamma, lam = 7, 3, 0.99, 0.95
    r, v = rng.normal(size=(steps, n)), rng.normal(size=(steps, n))
    term = (rng.random((steps, n)) < 0.2).astype(float)
    trunc = (rng.random((steps, n)) < 0.2).astype(float)
    fv, nv = rng.normal(size=(steps, n)), rng.normal(size=n)
    expected = [[0.0] * n for _ in range(steps)]
    for i in range(n):
        running = 0.0
        for t in reversed(range(steps)):
            done = term[t][i] or trunc[t][i]
            nxt = nv[i] if t == steps - 1 else v[t + 1][i]
            target = r[t][i]
            if not done:
                target += gamma * nxt
            elif trunc[t][i] and not term[t][i]:
                target += gamma * fv[t][i]
            running = (target - v[t][i]) + (0.0 if done else gamma * lam * running)
            expected[t][i] = running
    t = lambda a: torch.tensor(a, dtype=torch.float64)  # noqa: E731
    adv, _ = compute_gae(t(r), t(v), t(term), t(trunc), t(fv), t(nv), gamma, lam)
    assert np.allclose(adv.numpy(), np.array(expected), atol=1e-10)


def test_ppo_loss_matches_hand_computation() -> None:
    clip, vf, ent = 0.1, 0.5, 0.01
    old = [math.log(0.4), math.log(0.21)]
    new = [math.log(0.5), math.log(0.2)]
    adv = [1.0, -2.0]
    ratios = [0.5 / 0.4, 0.2 / 0.21]                  # 1.25 (clipped to 1.1), 0.952 (inside the range)
    pg = [max(-adv[0] * ratios[0], -adv[0] * 1.1), max(-adv[1] * ratios[1], -adv[1] * ratios[1])]
    policy_loss = (pg[0] + pg[1]) / 2
    new_v, old_v, returns = [1.0, 0.0], [0.8, 0.3], [1.5, -0.5]
    v_clipped = [0.8 + 0.1, 0.3 - 0.1]
    v_terms = [max((new_v[i] - returns[i]) ** 2, (v_clipped[i] - returns[i]) ** 2) for i in range(2)]
    value_loss = 0.5 * (v_terms[0] + v_terms[1]) / 2   # 0.5·(0.36 + 0.49)/2
    entropy = [1.2, 1.0]
    expected = policy_loss + vf * value_loss - ent * (entropy[0] + entropy[1]) / 2
    kl = sum((ratios[i] - 1) - math.log(ratios[i]) for i in range(2)) / 2
    t = lambda a: torch.tensor(a, dtype=torch.float64)  # noqa: E731
    loss, stats = ppo_loss(t(new), t(old), t(adv), t(new_v), t(old_v), t(returns), t(entropy), clip, True, vf, ent)
    assert loss.item() == pytest.approx(expected, abs=1e-9)
    assert value_loss == pytest.approx(0.2125)
    assert stats["policy_loss"].item() == pytest.approx(policy_loss, abs=1e-9)
    assert stats["value_loss"].item() == pytest.approx(value_loss, abs=1e-9)
    assert stats["approx_kl"].item() == pytest.approx(kl, abs=1e-9)
    assert stats["clipfrac"].item() == pytest.approx(0.5)
    loss_unclipped, stats_u = ppo_loss(t(new), t(old), t(adv), t(new_v), t(old_v), t(returns), t(entropy), clip,
                                       False, vf, ent)
    assert stats_u["value_loss"].item() == pytest.approx(0.5 * (0.25 + 0.25) / 2)


def test_ppo_loss_gradient_is_zero_for_clipped_samples() -> None:
    new = torch.tensor([math.log(0.5)], requires_grad=True)  # ratio 1.25 > 1.1 with positive advantage
    loss, _ = ppo_loss(new, torch.tensor([math.log(0.4)]), torch.tensor([1.0]), torch.zeros(1), torch.zeros(1),
                       torch.zeros(1), torch.zeros(1), 0.1, True, 0.5, 0.0)
    loss.backward()
    assert new.grad.item() == 0.0


def test_explained_variance() -> None:
    returns = torch.tensor([1.0, 2.0, 3.0, 4.0])
    assert explained_variance(returns, returns) == pytest.approx(1.0)
    assert explained_variance(torch.full((4,), 2.5), returns) == pytest.approx(0.0)


def test_minibatches_split_by_environment_and_keep_whole_sequences() -> None:
    space = spaces.Dict({"pointgoal": spaces.Box(-1, 1, (2,), np.float32)})
    st = RolloutStorage(5, 6, space, ("pointgoal",), 4, "cpu")
    st.actions[:] = torch.arange(6).view(1, 6)  # action = env index, at every step
    adv = torch.arange(6.0).view(1, 6).expand(5, 6)
    seen = []
    for batch in st.minibatches(adv, adv, 3, torch.Generator().manual_seed(0)):
        assert batch["actions"].shape == (5, 2) and batch["obs.pointgoal"].shape == (5, 2, 2)
        assert torch.equal(batch["actions"].float(), batch["advantages"])  # same envs everywhere
        assert (batch["actions"] == batch["actions"][0]).all()  # each column is one env's whole sequence
        seen += batch["actions"][0].tolist()
    assert sorted(seen) == list(range(6))
