"""The Gymnasium surface: env checker, make/make_vec, autoreset semantics against SyncVectorEnv,
zero-copy buffers, and bad input."""

from __future__ import annotations

from typing import Any

import gymnasium
import numpy as np
import pytest
from gymnasium.utils.env_checker import check_env
from gymnasium.vector import AutoresetMode, SyncVectorEnv

import avsim
from same_tree import assert_same_tree

# Small and quick: tiny images, few scenes and sources, short episodes.
SMALL: dict[str, Any] = {
    "width": 16,
    "height": 16,
    "num_scenes": 2,
    "sources_per_scene": 2,
    "max_steps": 12,
    "oracle_actions": True,
    "goal_info": True,
}


def test_check_env_passes_on_registered_single_env() -> None:
    env = gymnasium.make("avsim/AudioGoal-v0", **SMALL)
    check_env(env.unwrapped, skip_render_check=True)
    obs, info = env.reset(seed=0)
    assert obs["depth"].shape == (16, 16, 1) and obs["depth"].dtype == np.float32
    assert obs["spectrogram"].shape == (65, 26, 2)
    assert 0.0 <= obs["depth"].min() and obs["depth"].max() <= 1.0
    assert info["distance_to_goal"] > 0
    env.close()


def test_make_vec_with_vector_entry_point_steps() -> None:
    envs = gymnasium.make_vec(
        "avsim/AudioGoal-v0", num_envs=8, vectorization_mode="vector_entry_point", **SMALL
    )
    assert isinstance(envs.unwrapped, avsim.AudioGoalVectorEnv)
    assert envs.metadata["autoreset_mode"] == AutoresetMode.NEXT_STEP
    obs, _ = envs.reset(seed=1)
    assert obs["spectrogram"].shape == (8, 65, 26, 2)
    for _ in range(15):
        obs, reward, terminated, _, _ = envs.step(envs.action_space.sample())
        assert envs.single_observation_space.contains({k: v[0] for k, v in obs.items()})
        assert reward.shape == (8,) and terminated.dtype == np.bool_
    envs.close()


def test_pointgoal_task_and_44khz_spectrogram_shapes() -> None:
    env = gymnasium.make("avsim/AudioPointGoal-v0", **{**SMALL, "sample_rate": 44100})
    obs, _ = env.reset(seed=0)
    assert obs["spectrogram"].shape == (65, 69, 2)
    assert obs["pointgoal"].shape == (2,) and obs["pointgoal"][0] > 0
    env.close()


def _run_both(mode: AutoresetMode, steps: int = 40) -> None:
    ours = avsim.AudioGoalVectorEnv(3, autoreset_mode=mode, copy=True, **SMALL)
    reference = SyncVectorEnv([lambda: avsim.AudioGoalEnv(**SMALL) for _ in range(3)], autoreset_mode=mode)
    obs_a, info_a = ours.reset(seed=5)
    obs_b, info_b = reference.reset(seed=5)
    _assert_same(obs_a, obs_b)
    _assert_same(info_a, info_b)
    rng = np.random.default_rng(0)
    for _ in range(steps):
        # Mostly the oracle so that episodes end by STOP as well as by truncation.
        actions = np.where(rng.random(3) < 0.7, info_a["oracle_action"], rng.integers(0, 4, 3))
        if mode == AutoresetMode.DISABLED:
            done = np.zeros(3, bool)
        out_a = ours.step(actions)
        out_b = reference.step(actions)
        for a, b in zip(out_a, out_b, strict=True):
            _assert_same(a, b)
        info_a = out_a[4]
        if mode == AutoresetMode.DISABLED:
            done = out_a[2] | out_a[3]
            if done.any():
                obs_a, info_a = ours.reset(options={"reset_mask": done})
                obs_b, info_b = reference.reset(options={"reset_mask": done})
                _assert_same(obs_a, obs_b)
                _assert_same(info_a, info_b)
    ours.close()
    reference.close()


def _assert_same(a: Any, b: Any) -> None:
    assert_same_tree(a, b, exact=False)


@pytest.mark.parametrize("mode", [AutoresetMode.NEXT_STEP, AutoresetMode.SAME_STEP, AutoresetMode.DISABLED])
def test_autoreset_semantics_match_sync_vector_env(mode: AutoresetMode) -> None:
    _run_both(mode)


def test_observations_are_zero_copy_views_of_the_native_buffers() -> None:
    envs = avsim.AudioGoalVectorEnv(2, **SMALL)
    obs, _ = envs.reset(seed=0)
    first = obs["depth"]
    obs2, *_ = envs.step(np.array([2, 2]))
    assert obs2["depth"] is first, "the same buffer is returned every step"
    assert np.shares_memory(obs2["depth"], envs._native.buffers["depth"])
    envs.close()


def test_episode_statistics_arrive_with_a_mask_when_episodes_end() -> None:
    envs = avsim.AudioGoalVectorEnv(2, **{**SMALL, "max_steps": 500})
    _, infos = envs.reset(seed=3)
    seen = 0
    for _ in range(120):
        _, _, terminated, truncated, infos = envs.step(infos["oracle_action"])
        if "episode" in infos:
            mask = infos["_episode"]
            assert np.array_equal(mask, terminated | truncated)
            assert not truncated.any(), "the oracle stops before the step limit"
            assert np.all(infos["episode"]["success"][mask])
            assert np.allclose(infos["episode"]["spl"][mask], 1.0)
            assert np.allclose(infos["episode"]["sna"][mask], 1.0)
            seen += int(mask.sum())
    assert seen > 0
    envs.close()


def test_bad_inputs_raise_and_the_batch_stays_usable() -> None:
    envs = avsim.AudioGoalVectorEnv(2, **SMALL)
    envs.reset(seed=0)
    with pytest.raises(ValueError, match="4"):
        envs.step(np.array([1, 4]))
    with pytest.raises(ValueError, match="actions"):
        envs.step(np.array([1, 1, 1]))
    with pytest.raises(ValueError, match="integers"):
        envs.step(np.array([1.0, np.nan]))
    envs.step(np.array([1, 1]))
    envs.close()
    with pytest.raises(RuntimeError, match="closed"):
        envs.step(np.array([1, 1]))
    with pytest.raises(ValueError, match="smell"):
        avsim.AudioGoalVectorEnv(1, sensors=("depth", "smell"))
    with pytest.raises(ValueError, match="holdout"):
        avsim.AudioGoalVectorEnv(1, split="holdout")
    with pytest.raises(ValueError, match="bogus"):
        avsim.AudioGoalVectorEnv(1, bogus=3)


def test_malformed_dataset_file_is_named(tmp_path: Any) -> None:
    path = tmp_path / "episodes.jsonl"
    path.write_text("not json\n")
    with pytest.raises(ValueError, match="line 1"):
        avsim.AudioGoalVectorEnv(1, dataset=str(path))


def test_render_returns_first_person_view_beside_a_map() -> None:
    env = avsim.AudioGoalEnv(render_mode="rgb_array", **SMALL)
    env.reset(seed=0)
    env.step(1)
    frame = env.render()
    assert frame is not None and frame.dtype == np.uint8 and frame.shape == (256, 512, 3)
    assert frame[:, :256].std() > 1 and frame[:, 256:].std() > 1
    env.close()


def test_goal_info_is_the_agent_frame_goal_and_a_distance_range_bounds_new_episodes() -> None:
    env = avsim.AudioGoalVectorEnv(4, task="audiopointgoal", **SMALL)
    obs, infos = env.reset(seed=0)
    np.testing.assert_array_equal(infos["goal_vector"], obs["pointgoal"])
    env.set_distance_range(1.0, 2.0)
    env.reset(seed=1)
    assert all(1.0 <= e["geodesic_distance_m"] <= 2.0 for e in env.episodes())
    with pytest.raises(ValueError, match="min"):
        env.set_distance_range(3.0, 2.0)
    with pytest.raises(ValueError, match="both"):
        env.set_distance_range(3.0)
    env.set_distance_range()
    env.close()


def test_frameskip_one_is_accepted_and_others_are_an_unknown_keyword() -> None:
    """Wrappers such as TorchRL's GymEnv pass frameskip=1 to every env, and repeat actions
    themselves when the env answers a larger one with the TypeError of an unknown keyword."""
    gymnasium.make("avsim/AudioGoal-v0", frameskip=1, **SMALL).close()
    with pytest.raises(TypeError, match="unexpected keyword argument 'frameskip'"):
        gymnasium.make("avsim/AudioGoal-v0", frameskip=4, **SMALL)


def test_a_second_env_reads_its_traced_fields_from_cache_dir(tmp_path: Any) -> None:
    """The disk cache changes when fields are traced, never what is observed; a corrupted file is
    traced again."""
    config = dict(num_scenes=1, sources_per_scene=2, width=16, height=16, seed=3, cache_dir=str(tmp_path))

    def run() -> tuple[list[np.ndarray], dict[str, tuple[int, int]]]:
        env = avsim.AudioGoalVectorEnv(2, **config)
        obs, _ = env.reset(seed=0)
        seen = [obs["spectrogram"].copy()]
        for _ in range(5):
            obs, *_ = env.step(np.array([1, 2]))
            seen.append(obs["spectrogram"].copy())
        stats = {name: (hits, misses) for name, hits, misses, _ in env._native.cache_stats()}
        env.close()
        return seen, stats

    first, stats = run()
    assert stats["field files"] == (0, 2)
    files = sorted((tmp_path / "fields").iterdir())
    assert len(files) == 2
    second, stats = run()
    assert stats["field files"] == (2, 0)
    for a, b in zip(first, second, strict=True):
        np.testing.assert_array_equal(a, b)
    files[0].write_bytes(files[0].read_bytes()[:-9])  # truncated
    third, stats = run()
    assert stats["field files"] == (1, 1)
    for a, b in zip(first, third, strict=True):
        np.testing.assert_array_equal(a, b)
    nowhere = tmp_path / "a file"
    nowhere.write_text("")
    with pytest.raises(ValueError, match="cache_dir"):
        avsim.AudioGoalVectorEnv(1, **{**config, "cache_dir": str(nowhere)}).reset(seed=0)
