"""A CleanRL-style loop on avsim: the raw Gymnasium vector env from ``gymnasium.make_vec`` /
``avsim.integrations.cleanrl``, Gymnasium's own vector wrappers, the statistics of ended episodes in
every autoreset mode, and PPO written out as CleanRL's ``ppo.py`` does, for a few thousand frames."""

from __future__ import annotations

from typing import Any

import gymnasium
import numpy as np
import pytest
from gymnasium.vector import AutoresetMode
from gymnasium.wrappers.vector import RecordEpisodeStatistics

from avsim.integrations.cleanrl import finished_episodes, make_envs


def _random_episodes(envs: gymnasium.vector.VectorEnv, steps: int) -> list[tuple[float, int]]:
    """(return, length) of every episode that ended in ``steps`` random steps."""
    rng = np.random.default_rng(0)
    envs.reset(seed=3)
    ended = []
    for _ in range(steps):
        *_, infos = envs.step(rng.integers(1, 4, size=envs.num_envs))
        if (finished := finished_episodes(infos)) is not None:
            stats, mask = finished
            ended += [(float(stats["r"][i]), int(stats["l"][i])) for i in np.flatnonzero(mask)]
    return ended


def test_every_autoreset_mode_reports_the_same_episodes(small_env: dict[str, Any]) -> None:
    """Random actions that never STOP: every episode lasts max_steps, whatever the autoreset mode."""
    same = _random_episodes(make_envs(2, **small_env), 45)
    nxt = _random_episodes(make_envs(2, autoreset_mode="next_step", **small_env), 45)
    assert same and all(length == small_env["max_steps"] for _, length in same)
    # The first episode of each env saw the same actions in both modes (later ones do not: NEXT_STEP
    # spends a step, and so an action, on each reset).
    assert len(nxt) >= 2 and nxt[:2] == same[:2]


def test_make_vec_builds_the_native_vector_env(small_env: dict[str, Any]) -> None:
    envs = gymnasium.make_vec(
        "avsim/AudioGoal-v0",
        num_envs=3,
        vectorization_mode="vector_entry_point",
        autoreset_mode="same_step",
        **small_env,
    )
    assert envs.num_envs == 3 and envs.metadata["autoreset_mode"] == AutoresetMode.SAME_STEP
    assert _random_episodes(envs, 25)


def test_record_episode_statistics_agrees_with_avsims_own(small_env: dict[str, Any]) -> None:
    envs = RecordEpisodeStatistics(make_envs(2, **small_env))
    envs.reset(seed=0)
    rng = np.random.default_rng(1)
    for _ in range(45):
        *_, infos = envs.step(rng.integers(0, 4, size=2))
        if "episode" in infos:
            stats, mask = finished_episodes(infos)
            np.testing.assert_allclose(infos["episode"]["r"][mask], stats["r"][mask], rtol=1e-5, atol=1e-5)
            assert np.array_equal(infos["episode"]["l"][mask], stats["l"][mask])
    assert envs.episode_count > 0


def test_cleanrl_style_ppo_trains_a_few_thousand_frames(small_env: dict[str, Any]) -> None:
    torch = pytest.importorskip("torch")
    from torch import nn
    from torch.distributions import Categorical

    threads = torch.get_num_threads()
    torch.set_num_threads(1)
    torch.manual_seed(0)
    # Args (CleanRL's names): 4 envs × 128 steps per rollout, 4 rollouts = 2048 frames.
    num_envs, num_steps, iterations, gamma, gae_lambda, clip_coef = 4, 128, 4, 0.99, 0.95, 0.2
    envs = make_envs(num_envs, **small_env)
    obs_dim = sum(int(np.prod(envs.single_observation_space[k].shape)) for k in ("depth", "spectrogram"))

    def flat(obs: dict[str, np.ndarray]) -> torch.Tensor:
        parts = [obs[k].reshape(len(obs[k]), -1) for k in ("depth", "spectrogram")]
        return torch.as_tensor(np.concatenate(parts, axis=1))

    class Agent(nn.Module):
        def __init__(self) -> None:
            super().__init__()
            self.critic = nn.Sequential(nn.Linear(obs_dim, 64), nn.Tanh(), nn.Linear(64, 1))
            self.actor = nn.Sequential(
                nn.Linear(obs_dim, 64), nn.Tanh(), nn.Linear(64, envs.single_action_space.n)
            )

        def get_value(self, x: torch.Tensor) -> torch.Tensor:
            return self.critic(x).squeeze(-1)

        def get_action_and_value(self, x: torch.Tensor, action: torch.Tensor | None = None):
            dist = Categorical(logits=self.actor(x))
            action = dist.sample() if action is None else action
            return action, dist.log_prob(action), dist.entropy(), self.get_value(x)

    agent = Agent()
    optimizer = torch.optim.Adam(agent.parameters(), lr=3e-4)
    before = [p.detach().clone() for p in agent.parameters()]
    obs = torch.zeros(num_steps, num_envs, obs_dim)
    actions, logprobs, rewards, dones, values = (torch.zeros(num_steps, num_envs) for _ in range(5))
    next_obs, _ = envs.reset(seed=1)
    next_x, next_done = flat(next_obs), torch.zeros(num_envs)
    episodes = 0
    for _ in range(iterations):
        # --- rollout (plumbing: bootstrap a truncated episode from its final observation)
        for step in range(num_steps):
            obs[step], dones[step] = next_x, next_done
            with torch.no_grad():
                action, logprob, _, value = agent.get_action_and_value(next_x)
            actions[step], logprobs[step], values[step] = action, logprob, value
            next_obs, reward, terminations, truncations, infos = envs.step(action.numpy())
            reward = torch.as_tensor(reward, dtype=torch.float32)
            for i in np.flatnonzero(truncations & ~terminations):
                with torch.no_grad():
                    final = flat({k: v[None] for k, v in infos["final_obs"][i].items()})
                    reward[i] += gamma * agent.get_value(final)[0]
            rewards[step] = reward
            next_x = flat(next_obs)
            next_done = torch.as_tensor(np.logical_or(terminations, truncations), dtype=torch.float32)
            if (ended := finished_episodes(infos)) is not None:
                episodes += int(ended[1].sum())
        # --- GAE (algorithm)
        with torch.no_grad():
            next_value = agent.get_value(next_x)
            advantages, lastgaelam = torch.zeros_like(rewards), 0.0
            for t in reversed(range(num_steps)):
                nextnonterminal = 1.0 - (next_done if t == num_steps - 1 else dones[t + 1])
                nextvalues = next_value if t == num_steps - 1 else values[t + 1]
                delta = rewards[t] + gamma * nextvalues * nextnonterminal - values[t]
                advantages[t] = lastgaelam = delta + gamma * gae_lambda * nextnonterminal * lastgaelam
            returns = advantages + values
        # --- PPO epochs (algorithm)
        b_obs, b_actions, b_logprobs = obs.reshape(-1, obs_dim), actions.reshape(-1), logprobs.reshape(-1)
        b_advantages, b_returns = advantages.reshape(-1), returns.reshape(-1)
        for mb in torch.randperm(num_steps * num_envs).split(256):
            _, newlogprob, entropy, newvalue = agent.get_action_and_value(b_obs[mb], b_actions[mb].long())
            ratio = (newlogprob - b_logprobs[mb]).exp()
            adv = (b_advantages[mb] - b_advantages[mb].mean()) / (b_advantages[mb].std() + 1e-8)
            pg_loss = torch.max(-adv * ratio, -adv * ratio.clamp(1 - clip_coef, 1 + clip_coef)).mean()
            v_loss = 0.5 * ((newvalue - b_returns[mb]) ** 2).mean()
            loss = pg_loss - 0.01 * entropy.mean() + 0.5 * v_loss
            assert torch.isfinite(loss)
            optimizer.zero_grad()
            loss.backward()
            optimizer.step()
    envs.close()
    torch.set_num_threads(threads)
    assert episodes > 0
    assert any(not torch.equal(a, b) for a, b in zip(before, agent.parameters(), strict=True))
