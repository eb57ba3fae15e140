"""Stable-Baselines3: avsim's native vector env as an SB3 ``VecEnv``. ::

    from stable_baselines3 import PPO
    from avsim.integrations.sb3 import make_vec_env

    venv = make_vec_env(8, width=64, height=64)
    model = PPO("MultiInputPolicy", venv, n_steps=128, verbose=1)
    model.learn(20_000)

:class:`AvsimVecEnv` adapts an :class:`avsim.AudioGoalVectorEnv` in SAME_STEP autoreset mode (what
:func:`make_vec_env` builds): the envs step together in Rust, with no subprocess per env as
``SubprocVecEnv`` would need. Ended episodes give SB3 what its own ``Monitor`` + ``DummyVecEnv``
would: ``terminal_observation``, ``TimeLimit.truncated``, ``episode`` (``r``, ``l`` and avsim's
``success``, ``spl``, …) and ``is_success``, so ``rollout/ep_rew_mean`` and
``rollout/success_rate`` are logged with no wrapper. SB3's ``VecCheckNan`` and the other ``VecEnv``
wrappers apply as usual; for one env, ``stable_baselines3.common.env_checker.check_env`` passes on
``gymnasium.make("avsim/AudioGoal-v0")``.
"""

from __future__ import annotations

import time
from collections.abc import Iterable, Sequence
from typing import Any

import numpy as np
from gymnasium.vector import AutoresetMode, VectorEnv
from stable_baselines3.common.vec_env import VecEnv

from avsim.integrations.cleanrl import finished_episodes
from avsim.vector_env import AudioGoalVectorEnv


def make_vec_env(num_envs: int, *, task: str = "audiogoal", **config: Any) -> AvsimVecEnv:
    """``num_envs`` avsim envs as one SB3 ``VecEnv``; ``config`` as for
    :class:`avsim.AudioGoalVectorEnv` (``width``, ``height``, ``sensors``, ``seed``, …)."""
    if "autoreset_mode" in config:
        raise ValueError("make_vec_env sets autoreset_mode itself (SB3 needs same_step); leave it out")
    env = AudioGoalVectorEnv(num_envs, task=task, autoreset_mode=AutoresetMode.SAME_STEP, **config)
    return AvsimVecEnv(env)


class AvsimVecEnv(VecEnv):
    """SB3 ``VecEnv`` over a Gymnasium ``VectorEnv`` (avsim's) in SAME_STEP autoreset mode.

    Observations are copied once per step unless the env already copies them (avsim's buffers are
    overwritten by the next step, and SB3 keeps the previous observation across a step).
    ``env_time`` adds up the seconds spent inside the wrapped env's ``step``.
    """

    def __init__(self, env: VectorEnv) -> None:
        mode = env.metadata.get("autoreset_mode")
        if mode != AutoresetMode.SAME_STEP:
            raise ValueError(
                f"AvsimVecEnv needs a vector env with autoreset_mode=SAME_STEP, got {mode!r}: build it "
                "with avsim.integrations.sb3.make_vec_env(...) or "
                "AudioGoalVectorEnv(..., autoreset_mode='same_step')"
            )
        self.env = env
        self.actions: np.ndarray | None = None
        self.env_time = 0.0
        self._copy = not getattr(env, "copy", False)
        super().__init__(env.num_envs, env.single_observation_space, env.single_action_space)

    def reset(self) -> dict[str, np.ndarray]:
        given = [s for s in self._seeds if s is not None]
        if given and len(given) != self.num_envs:
            raise ValueError(f"seed every env or none: got seeds {self._seeds}")
        obs, _ = self.env.reset(seed=[int(s) for s in given] if given else None)
        self._reset_seeds()
        self._reset_options()
        self.reset_infos = [{} for _ in range(self.num_envs)]
        return self._own(obs)

    def step_async(self, actions: np.ndarray) -> None:
        self.actions = np.asarray(actions, dtype=np.int64).reshape(self.num_envs)

    def step_wait(self) -> tuple[dict[str, np.ndarray], np.ndarray, np.ndarray, list[dict[str, Any]]]:
        if self.actions is None:
            raise RuntimeError("step_async() must come before step_wait()")
        tic = time.perf_counter()
        obs, rewards, terminated, truncated, infos = self.env.step(self.actions)
        self.env_time += time.perf_counter() - tic
        self.actions = None
        dones = np.logical_or(terminated, truncated)
        out: list[dict[str, Any]] = [{} for _ in range(self.num_envs)]
        final_obs = infos.get("final_obs")
        ended = finished_episodes(infos)
        for i in np.flatnonzero(dones):
            info = out[i]
            info["TimeLimit.truncated"] = bool(truncated[i] and not terminated[i])
            if final_obs is not None:
                info["terminal_observation"] = final_obs[i]
            if ended is not None and ended[1][i]:
                stats = {k: v[i].item() for k, v in ended[0].items()}
                info["episode"] = stats
                if "success" in stats:
                    info["is_success"] = bool(stats["success"])
        return self._own(obs), np.asarray(rewards, dtype=np.float32), dones, out

    def close(self) -> None:
        self.env.close()

    def get_images(self) -> Sequence[np.ndarray | None]:
        frames = self.env.render()
        return [None] * self.num_envs if frames is None else list(frames)

    def get_attr(self, attr_name: str, indices: Any = None) -> list[Any]:
        value = getattr(self.env, attr_name)
        return [value for _ in self._indices(indices)]

    def set_attr(self, attr_name: str, value: Any, indices: Any = None) -> None:
        setattr(self.env, attr_name, value)

    def env_method(
        self, method_name: str, *method_args: Any, indices: Any = None, **method_kwargs: Any
    ) -> list:
        """Calls ``method_name`` of the vector env once (its methods act on every env) and returns
        its result for each of ``indices``."""
        result = getattr(self.env, method_name)(*method_args, **method_kwargs)
        return [result for _ in self._indices(indices)]

    def env_is_wrapped(self, wrapper_class: type, indices: Any = None) -> list[bool]:
        return [False for _ in self._indices(indices)]

    def _indices(self, indices: Any) -> Iterable[int]:
        if indices is None:
            return range(self.num_envs)
        return [indices] if isinstance(indices, int) else list(indices)

    def _own(self, obs: dict[str, np.ndarray]) -> dict[str, np.ndarray]:
        return {k: v.copy() for k, v in obs.items()} if self._copy else dict(obs)
