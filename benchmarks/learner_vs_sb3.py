"""End-to-end PPO training throughput on avsim: dmtf's ``cpu-default`` learner vs Stable-Baselines3's
PPO with the *same encoders*, in one process, on the same env settings, one after the other.

Every learner trains ``--frames`` frames from a fresh env (so every learner pays the scene warm-up and
first visits). Reported per learner: frames/s over the whole run (rollouts and updates) and where the
wall time went — inside ``env.step``, acting (policy forward, copies, bookkeeping) and the PPO update.

Peers, all over :class:`AvsimVecEnv` (a thin adapter from avsim's Gymnasium ``VectorEnv`` in SAME_STEP
mode to SB3's ``VecEnv``) and all with dmtf's encoders as SB3 features extractor (the same fusion
module the dmtf policy uses, the same sizes):

- ``SB3 PPO, dmtf's PPO settings``: ``n_steps``, ``batch_size``, ``n_epochs``, lr, clip, coefficients
  as the cpu-default preset — the same number of gradient passes per frame as dmtf;
- ``SB3 PPO, SB3's defaults`` (``n_epochs=10``, ``batch_size=64``; rollout length as dmtf's): how a
  user who plugs avsim into SB3 as documented would train;
- with ``--recurrent``: ``sb3_contrib.RecurrentPPO`` (LSTM), the like-for-like recurrent peer.

SB3 is a feed-forward policy (no GRU replay), so it does less work per frame than dmtf. Each learner
uses its own threading: dmtf the preset's ``train.torch_threads``, SB3 torch's default (all cores).

    python benchmarks/learner_vs_sb3.py [--frames 65536] [--recurrent] [--json runs/learner_vs_sb3.json]
"""

from __future__ import annotations

import argparse
import json
import sys
import tempfile
import time
from pathlib import Path

import gymnasium
import torch
from stable_baselines3 import PPO
from stable_baselines3.common.torch_layers import BaseFeaturesExtractor

import avsim  # noqa: F401  (registers the avsim/ env ids)
from avsim.integrations.sb3 import AvsimVecEnv

sys.path.insert(0, str(Path(__file__).resolve().parents[1] / "python"))
from dmtf import config as C
from dmtf.envs import env_kwargs
from dmtf.models import VARIANTS
from dmtf.models.encoders import ObsSpec
from dmtf.trainer import Trainer

DEFAULT_THREADS = torch.get_num_threads()


class FusionExtractor(BaseFeaturesExtractor):
    """dmtf's fusion module for ``variant`` (the encoders of the dmtf policy) as SB3 features."""

    def __init__(self, observation_space, spec: ObsSpec, model_cfg: C.ModelConfig) -> None:
        fusion = VARIANTS[model_cfg.variant](spec, model_cfg)
        super().__init__(observation_space, features_dim=fusion.output_size)
        self.fusion = fusion

    def forward(self, obs):
        return self.fusion(obs)[0]


def _cfg(args) -> C.Config:
    cfg = C.preset("cpu-default")
    C.apply_overrides(
        cfg,
        [
            f"model.variant={args.variant}",
            f"train.total_steps={args.frames}",
            "train.progress=false",
            "train.eval_episodes=0",
            f"train.checkpoint_interval={10**6}",
            *args.set,
        ],
    )
    return C.validate(cfg)


def run_dmtf(args, out: Path) -> dict:
    cfg = _cfg(args)
    cfg.train.out = str(out / "dmtf")
    summary = Trainer(cfg).run()
    split = summary["time_split"]
    return {
        "learner": f"dmtf cpu-default ({cfg.model.variant}, GRU {cfg.model.hidden_size})",
        "settings": f"{cfg.ppo.epochs} epochs × {cfg.ppo.num_minibatches} minibatches, "
        f"{cfg.train.torch_threads} torch threads"
        + (", next rollout collected during the update" if cfg.train.overlap_rollout else ""),
        "parameters": summary["parameters"],
        "fps": summary["fps"],
        "env": split["env"],
        "act": split["act"],
        "update": split["update"],
    }


def run_sb3(args, *, defaults: bool, recurrent: bool = False) -> dict:
    cfg = _cfg(args)
    torch.set_num_threads(DEFAULT_THREADS)
    env = gymnasium.make_vec(
        cfg.env.id, num_envs=cfg.env.num_envs, vectorization_mode="vector_entry_point", **env_kwargs(cfg)
    )
    spec = ObsSpec.from_space(env.single_observation_space)
    venv = AvsimVecEnv(env)
    p = cfg.ppo
    extractor = {
        "features_extractor_class": FusionExtractor,
        "features_extractor_kwargs": {"spec": spec, "model_cfg": cfg.model},
        "share_features_extractor": True,
    }
    if recurrent:
        from sb3_contrib import RecurrentPPO

        algo, policy, arch = (
            RecurrentPPO,
            "MultiInputLstmPolicy",
            {"lstm_hidden_size": cfg.model.hidden_size, "shared_lstm": True, "enable_critic_lstm": False},
        )
        arch["net_arch"] = []
    else:
        algo, policy, arch = PPO, "MultiInputPolicy", {"net_arch": [cfg.model.hidden_size]}
    frames_per_rollout = p.num_steps * cfg.env.num_envs
    ppo_kwargs = (
        {"batch_size": 64, "n_epochs": 10}
        if defaults
        else {"batch_size": frames_per_rollout // p.num_minibatches, "n_epochs": p.epochs}
    )
    model = algo(
        policy,
        venv,
        n_steps=p.num_steps,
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
        **ppo_kwargs,
    )
    train_time = [0.0]
    train = model.train

    def timed_train() -> None:
        tic = time.perf_counter()
        train()
        train_time[0] += time.perf_counter() - tic

    model.train = timed_train
    params = sum(q.numel() for q in model.policy.parameters())
    tic = time.perf_counter()
    model.learn(total_timesteps=args.frames)
    wall = time.perf_counter() - tic
    venv.close()
    name = "sb3-contrib RecurrentPPO (LSTM)" if recurrent else "SB3 PPO (MLP)"
    epochs, batch = ppo_kwargs["n_epochs"], ppo_kwargs["batch_size"]
    return {
        "learner": f"{name} + dmtf's {cfg.model.variant} encoders",
        "settings": f"{'SB3 defaults' if defaults else 'dmtf settings'}: {epochs} epochs, batch {batch}, "
        f"{DEFAULT_THREADS} torch threads",
        "parameters": params,
        "fps": model.num_timesteps / wall,
        "env": venv.env_time / wall,
        "act": (wall - venv.env_time - train_time[0]) / wall,
        "update": train_time[0] / wall,
    }


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    ap.add_argument("--frames", type=int, default=65536, help="frames per learner")
    ap.add_argument("--variant", default="dmtf", help="policy variant (the encoders all learners share)")
    ap.add_argument("--set", action="append", default=[], metavar="KEY=VALUE", help="dmtf config override")
    ap.add_argument("--recurrent", action="store_true", help="also run sb3-contrib's RecurrentPPO")
    ap.add_argument("--json", help="also write the rows here")
    args = ap.parse_args()
    rows = []
    with tempfile.TemporaryDirectory() as tmp:
        rows.append(run_dmtf(args, Path(tmp)))
        print(rows[-1], flush=True)
        for defaults in (False, True):
            rows.append(run_sb3(args, defaults=defaults))
            print(rows[-1], flush=True)
        if args.recurrent:
            rows.append(run_sb3(args, defaults=False, recurrent=True))
            print(rows[-1], flush=True)
    cfg = _cfg(args)
    env = C.check_env(cfg.env)
    print(
        f"\n{args.frames:,} frames each; {cfg.env.num_envs} envs × {cfg.ppo.num_steps} steps, "
        f"{env['width']}×{env['height']} depth + {env['sample_rate'] // 1000} kHz spectrogram\n"
    )
    print(
        "| learner | settings | parameters | frames/s | dmtf is this many times faster | env | act | update |"
    )
    print("|---|---|---|---|---|---|---|---|")
    for r in rows:
        ratio = rows[0]["fps"] / r["fps"]
        print(
            f"| {r['learner']} | {r['settings']} | {r['parameters']:,} | {r['fps']:.0f} | "
            f"{ratio:.2f}× | {r['env']:.0%} | {r['act']:.0%} | {r['update']:.0%} |"
        )
    if any(r["env"] + r["act"] + r["update"] > 1.01 for r in rows):
        print("\n(an overlapped rollout runs its env and act during the update: shares add up to > 100 %)")
    if args.json:
        Path(args.json).write_text(json.dumps(rows, indent=2))


if __name__ == "__main__":
    main()
