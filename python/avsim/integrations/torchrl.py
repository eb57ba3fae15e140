"""TorchRL: avsim as a TorchRL environment, one env or a batch stepped in Rust. ::

    from torchrl.collectors import Collector  # SyncDataCollector before TorchRL 0.11
    from avsim.integrations.torchrl import make_env

    env = make_env(8, width=64, height=64)  # batch_size [8]
    collector = Collector(env, policy, frames_per_batch=1024, total_frames=100_000)

``make_env(None, ...)`` is ``torchrl.envs.GymEnv("avsim/AudioGoal-v0", ...)`` (which works as it
is too); ``make_env(n, ...)`` wraps :class:`avsim.AudioGoalVectorEnv` with autoreset DISABLED,
the mode TorchRL prefers (it resets finished envs itself through ``reset_mask``; NEXT_STEP, the
vector env's default, is refused by TorchRL), and with copied observations (TorchRL turns numpy
arrays into tensors that share their memory, and avsim overwrites its buffers every step).
Actions are integer indices (``categorical_action_encoding=True``) unless told otherwise.
"""

from __future__ import annotations

from typing import Any

from gymnasium.vector import AutoresetMode
from torchrl.envs import GymWrapper

from avsim.env import AudioGoalEnv
from avsim.vector_env import AudioGoalVectorEnv


def make_env(
    num_envs: int | None = None,
    *,
    task: str = "audiogoal",
    device: str = "cpu",
    categorical_action_encoding: bool = True,
    **config: Any,
) -> GymWrapper:
    """A TorchRL env over one avsim env (``num_envs=None``, batch size ``[]``) or over
    ``num_envs`` stepped together in Rust (batch size ``[num_envs]``); ``config`` as for
    :class:`avsim.AudioGoalVectorEnv`."""
    if "autoreset_mode" in config:
        raise ValueError("make_env sets autoreset_mode itself (TorchRL needs disabled); leave it out")
    env: AudioGoalEnv | AudioGoalVectorEnv
    if num_envs is None:
        env = AudioGoalEnv(task=task, **config)
    else:
        env = AudioGoalVectorEnv(
            num_envs, task=task, autoreset_mode=AutoresetMode.DISABLED, copy=True, **config
        )
    return GymWrapper(env, categorical_action_encoding=categorical_action_encoding, device=device)
