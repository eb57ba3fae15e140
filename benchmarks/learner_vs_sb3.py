"""End-to-end PPO training throughput on avsim: dmtf (AV-Nav and DMTF, small and reference sizes) vs
Stable-Baselines3's PPO, in the same process, on the same env settings.

Every learner trains ``--frames`` frames from a fresh env (cold caches for all) with the same rollout
length, epochs, minibatches and one torch thread. Reported: frames/s over the whole run (rollouts and
updates) and the share of wall time spent inside ``env.step``.

Two SB3 peers, both with the same AV-Nav visual and audio CNNs dmtf uses as features extractor (SB3's
NatureCNN cannot take a 65×26 spectrogram), over :class:`AvsimVecEnv`, a thin adapter from avsim's
Gymnasium ``VectorEnv`` to SB3's ``VecEnv``:

- ``stable_baselines3.PPO`` with ``MultiInputPolicy`` and one hidden layer of ``hidden_size``
  (feed-forward: no recurrent state, so less work per frame than any dmtf policy);
- ``sb3_contrib.RecurrentPPO`` with ``MultiInputLstmPolicy``, one shared LSTM of ``hidden_size``
  (the like-for-like recurrent peer of dmtf's GRU policies). Skipped when sb3-contrib is missing.

    python benchmarks/learner_vs_sb3.py [--frames 4096] [--num-envs 8] [--size 64]
"""

from __future__ import annotations

import argparse
import json
import sys
import tempfile
import time
from pathlib import Path

import gymnasium
import numpy as np
import torch
from stable_baselines3 import PPO
from stable_baselines3.common.torch_layers import BaseFeaturesExtractor
from stable_baselines3.common.vec_env import VecEnv

import avsim  # noqa: F401  (registers the avsim/ env ids)

sys.path.insert(0, str(Path(__file__).resolve().parents[1] / "python"))
from dmtf import config as C
from dmtf.envs import env_kwargs, finished_episodes
from dmtf.models.encoders import AudioCNN, ObsSpec, VisualCNN
from dmtf.trainer import Trainer


class AvsimVecEnv(VecEnv):
    """SB3 ``VecEnv`` over an avsim ``AudioGoalVectorEnv`` in SAME_STEP autoreset mode.

    Observations are copied (avsim returns views of buffers the next step overwrites, and SB3 keeps
    the previous observation across a step). Ended episodes put ``terminal_observation``,
    ``TimeLimit.truncated`` and SB3's ``episode`` dict (``r``, ``l``) into that env's info.
    """

    def __init__(self, env: gymnasium.vector.VectorEnv) -> None:
        super().__init__(env.num_envs, env.single_observation_space, env.single_action_space)
        self.env, self.actions, self.env_time = env, None, 0.0

    def reset(self):
        obs, _ = self.env.reset(seed=self._seeds[0] if self._seeds and self._seeds[0] is not None else None)
        self._reset_seeds()
        return {k: np.array(v) for k, v in obs.items()}

    def step_async(self, actions: np.ndarray) -> None:
        self.actions = np.asarray(actions, np.int64)

    def step_wait(self):
        tic = time.perf_counter()
        obs, rewards, terminated, truncated, infos = self.env.step(self.actions)
        self.env_time += time.perf_counter() - tic
        obs = {k: np.array(v) for k, v in obs.items()}
        dones = np.asarray(terminated) | np.asarray(truncated)
        out = [{} for _ in range(self.num_envs)]
        ended = finished_episodes(infos)
        final = infos.get("final_obs")
        for i in np.flatnonzero(dones):
            info = out[i]
            info["TimeLimit.truncated"] = bool(truncated[i] and not terminated[i])
            if isinstance(final, dict):
                info["terminal_observation"] = {k: np.array(v[i]) for k, v in final.items()}
            elif final is not None:
                info["terminal_observation"] = final[i]
            if ended is not None and ended[1][i]:
                info["episode"] = {"r": float(ended[0]["r"][i]), "l": int(ended[0]["l"][i])}
        return obs, np.asarray(rewards, np.float32), dones, out

    def close(self) -> None:
        self.env.close()

    def get_attr(self, attr_name, indices=None):
        return [getattr(self.env, attr_name, None) for _ in self._get_indices(indices)]

    def set_attr(self, attr_name, value, indices=None) -> None:
        setattr(self.env, attr_name, value)

    def env_method(self, method_name, *args, indices=None, **kwargs):
        return [getattr(self.env, method_name)(*args, **kwargs) for _ in self._get_indices(indices)]

    def env_is_wrapped(self, wrapper_class, indices=None):
        return [False for _ in self._get_indices(indices)]

    def _get_indices(self, indices):
        if indices is None:
            return range(self.num_envs)
        return [indices] if isinstance(indices, int) else indices


class AvNavExtractor(BaseFeaturesExtractor):
    """dmtf's AV-Nav visual + audio CNNs (channel-last inputs), concatenated."""

    def __init__(self, observation_space, spec: ObsSpec, feature_size: int) -> None:
        super().__init__(observation_space, features_dim=2 * feature_size)
        self.visual, self.audio = VisualCNN(spec, feature_size), AudioCNN(spec, feature_size)

    def forward(self, obs):
        return torch.cat([self.visual(obs), self.audio(obs)], dim=-1)


def _cfg(args, variant: str, reference: bool) -> C.Config:
    cfg = C.preset("cpu-default")
    sets = [
        f"model.variant={variant}",
        f"env.num_envs={args.num_envs}",
        f"env.width={args.size}",
        f"env.height={args.size}",
        f"ppo.num_steps={args.num_steps}",
        f"train.total_steps={args.frames}",
        "train.progress=false",
        "train.eval_episodes=0",
        "train.torch_threads=1",
        f"train.checkpoint_interval={10**6}",
    ]
    C.apply_overrides(cfg, sets)
    if reference:  # the config dataclass defaults are the authors' / SoundSpaces' sizes
        ref = C.ModelConfig(variant=variant)
        cfg.model = ref
    return C.validate(cfg)


def run_dmtf(args, variant: str, reference: bool, out: Path) -> dict:
    cfg = _cfg(args, variant, reference)
    cfg.train.out = str(out / f"{variant}-{'ref' if reference else 'small'}")
    summary = Trainer(cfg).run()
    return {
        "learner": f"dmtf {variant} ({'reference' if reference else 'small'})",
        "parameters": summary["parameters"],
        "fps": summary["fps"],
        "env_share": summary["env_time_share"],
    }


def run_sb3(args, reference: bool, recurrent: bool = False) -> dict:
    cfg = _cfg(args, "av-nav", reference)
    env = gymnasium.make_vec(
        cfg.env.id, num_envs=cfg.env.num_envs, vectorization_mode="vector_entry_point", **env_kwargs(cfg)
    )
    spec = ObsSpec.from_space(env.single_observation_space, tuple(cfg.env.sensors), cfg.env.sample_rate)
    venv = AvsimVecEnv(env)
    p = cfg.ppo
    extractor = {
        "features_extractor_class": AvNavExtractor,
        "features_extractor_kwargs": {"spec": spec, "feature_size": cfg.model.feature_size},
        "share_features_extractor": True,
    }
    if recurrent:
        from sb3_contrib import RecurrentPPO

        algo, policy, arch = (
            RecurrentPPO,
            "MultiInputLstmPolicy",
            {
                "lstm_hidden_size": cfg.model.hidden_size,
                "shared_lstm": True,
                "enable_critic_lstm": False,
                "net_arch": [],
            },
        )
    else:
        algo, policy, arch = PPO, "MultiInputPolicy", {"net_arch": [cfg.model.hidden_size]}
    model = algo(
        policy,
        venv,
        n_steps=p.num_steps,
        batch_size=p.num_steps * cfg.env.num_envs // p.num_minibatches,
        n_epochs=p.epochs,
        learning_rate=p.lr,
        clip_range=p.clip_coef,
        ent_coef=p.entropy_coef,
        vf_coef=p.value_coef,
        max_grad_norm=p.max_grad_norm,
        gamma=p.gamma,
        gae_lambda=p.gae_lambda,
        policy_kwargs=extractor | arch,
        device="cpu",
        seed=cfg.train.seed,
        verbose=0,
    )
    params = sum(q.numel() for q in model.policy.parameters())
    tic = time.perf_counter()
    model.learn(total_timesteps=args.frames)
    wall = time.perf_counter() - tic
    frames = model.num_timesteps
    venv.close()
    name = "sb3-contrib RecurrentPPO, LSTM" if recurrent else "SB3 PPO MultiInputPolicy, MLP"
    return {
        "learner": f"{name} + AV-Nav CNNs ({'reference' if reference else 'small'})",
        "parameters": params,
        "fps": frames / wall,
        "env_share": venv.env_time / wall,
    }


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    ap.add_argument("--frames", type=int, default=4096, help="frames per learner")
    ap.add_argument("--num-envs", type=int, default=8)
    ap.add_argument("--num-steps", type=int, default=64, help="rollout length per env")
    ap.add_argument("--size", type=int, default=64, help="depth image side in pixels")
    ap.add_argument("--json", help="also write the rows here")
    args = ap.parse_args()
    torch.set_num_threads(1)
    try:
        import sb3_contrib  # noqa: F401
    except ImportError:
        print("sb3-contrib not installed: the RecurrentPPO row is skipped (pip install sb3-contrib)")
        recurrent_peers: tuple[bool, ...] = (False,)
    else:
        recurrent_peers = (False, True)
    rows = []
    with tempfile.TemporaryDirectory() as tmp:
        for reference in (False, True):
            for recurrent in recurrent_peers:
                rows.append(run_sb3(args, reference, recurrent))
                print(rows[-1], flush=True)
            for variant in ("av-nav", "dmtf"):
                rows.append(run_dmtf(args, variant, reference, Path(tmp)))
                print(rows[-1], flush=True)
    print(
        f"\n{args.frames} frames each, {args.num_envs} envs × {args.num_steps} steps, "
        f"{args.size}×{args.size} depth + 16 kHz spectrogram, 1 torch thread\n"
    )
    print("| learner | parameters | frames/s | env share of wall time |")
    print("|---|---|---|---|")
    for r in rows:
        print(f"| {r['learner']} | {r['parameters']:,} | {r['fps']:.0f} | {r['env_share']:.0%} |")
    if args.json:
        Path(args.json).write_text(json.dumps(rows, indent=2))


if __name__ == "__main__":
    main()
