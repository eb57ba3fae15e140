"""What two threads of the learner can get out of this machine's cores at once.

With ``train.overlap_rollout`` the rollout collector (env step + acting) and the PPO update run in
two threads. This measures why overlapping them buys less than two cores' worth:

1. dense math side by side: a single-thread 1024² float32 matrix product alone, then two of them
   in two processes at once (GFLOP/s each; their sum over the alone figure is what two threads of
   dense math gain here);
2. acting beside other work: one ``ActorCritic.act`` call for 16 envs of the ``cpu-default``
   policy (1 torch thread), alone, beside a thread running GIL-free matrix products, beside a
   thread running the PPO update (forward + backward of the preset's minibatches), and beside a
   thread of pure Python (which holds the GIL);
3. the env alone: 16 envs of the preset, random actions, on 1 and on 2 avsim worker threads.

    python benchmarks/learner_contention.py [--json runs/learner_contention.json]

Run it on a quiet machine: every row shares the cores with whatever else runs.
"""

from __future__ import annotations

import argparse
import json
import os
import subprocess
import sys
import threading
import time
from collections.abc import Callable
from pathlib import Path

import numpy as np
import torch

sys.path.insert(0, str(Path(__file__).resolve().parents[1] / "python"))
import avsim
from dmtf import config as C
from dmtf.models import build_policy
from dmtf.models.encoders import ObsSpec
from dmtf.ppo import minibatch_loss
from dmtf.rollout import Rollout

MATMUL_SIZE = 1024
"""Side of the square matrices of the dense-math probe."""


def matmul_gflops(seconds: float = 2.0) -> float:
    """GFLOP/s of repeated single-thread MATMUL_SIZE² products for about ``seconds``."""
    torch.set_num_threads(1)
    a = torch.rand(MATMUL_SIZE, MATMUL_SIZE)
    a @ a
    count, start = 0, time.perf_counter()
    while time.perf_counter() - start < seconds:
        a @ a
        count += 1
    return count * 2 * MATMUL_SIZE**3 / (time.perf_counter() - start) / 1e9


def dense_math_side_by_side() -> dict[str, float]:
    """GFLOP/s alone and of two processes at once (each in a fresh interpreter)."""
    probe = [sys.executable, __file__, "--matmul-probe"]
    alone = float(subprocess.run(probe, capture_output=True, text=True, check=True).stdout)
    pair = [subprocess.Popen(probe, stdout=subprocess.PIPE, text=True) for _ in range(2)]
    together = [float(p.communicate()[0]) for p in pair]
    return {
        "alone": alone,
        "pair_a": together[0],
        "pair_b": together[1],
        "pair_sum_over_alone": sum(together) / alone,
    }


NUM_ACTIONS = len(avsim.ACTION_NAMES)
"""The env's actions (no env is built here: the observations are random)."""


def _policy_and_batches(cfg: C.Config) -> tuple[torch.nn.Module, dict, list]:
    """The preset's policy and two PPO minibatches of random observations of its shapes."""
    env = C.check_env(cfg.env)
    spec = ObsSpec(tuple(env["sensors"]), env["height"], env["width"], 65, 26)
    policy = build_policy(cfg.model.variant, spec, cfg.model, cfg.aids, num_actions=NUM_ACTIONS)
    n, steps = cfg.env.num_envs, cfg.ppo.num_steps
    shapes = {
        "depth": ((env["height"], env["width"], 1), torch.float32),
        "spectrogram": ((65, 26, 2), torch.float32),
    }
    ro = Rollout(
        num_steps=steps,
        num_envs=n,
        obs_shapes={k: shapes[k] for k in spec.sensors},
        target_shapes={"goal_vector": ((2,), torch.float32)} if cfg.aids.goal_head_coef > 0 else {},
        hidden_size=cfg.model.hidden_size,
        device="cpu",
    )
    gen = torch.Generator().manual_seed(0)
    for buf in ro.obs.values():
        buf.uniform_(0, 1, generator=gen)
    ro.actions.random_(0, NUM_ACTIONS, generator=gen)
    noise = torch.randn(steps, n, generator=gen)
    batches = list(
        ro.minibatches(
            advantages=noise,
            returns=noise,
            sequence_length=cfg.ppo.sequence_length,
            num_minibatches=cfg.ppo.num_minibatches,
            generator=gen,
        )
    )
    obs = {k: v[0] for k, v in ro.obs.items()}
    return policy, obs, batches


def acting_beside_other_work(cfg: C.Config, calls: int = 150) -> dict[str, float]:
    """Milliseconds per 16-env ``act`` call alone and beside each kind of background thread."""
    torch.set_num_threads(1)
    policy, obs, batches = _policy_and_batches(cfg)
    learner = build_policy(
        cfg.model.variant, policy.fusion.spec, cfg.model, cfg.aids, num_actions=NUM_ACTIONS
    ).train()
    policy.eval()
    hidden, starts = policy.initial_hidden(cfg.env.num_envs), torch.zeros(cfg.env.num_envs)
    stop = threading.Event()

    def matmuls() -> None:
        a = torch.rand(2048, 2048)
        while not stop.is_set():
            a @ a

    def update() -> None:
        while not stop.is_set():
            for batch in batches:
                loss, _ = minibatch_loss(
                    learner, batch, cfg=cfg.ppo, aids=cfg.aids, clip_coef=0.1, amp_mode="off"
                )
                loss.backward()

    def pure_python() -> None:
        total = 0
        while not stop.is_set():
            for i in range(1000):
                total += i

    rows: dict[str, float] = {}
    backgrounds: list[tuple[str, Callable[[], None] | None]] = [
        ("alone", None),
        ("beside GIL-free matrix products", matmuls),
        ("beside the PPO update", update),
        ("beside pure Python (holds the GIL)", pure_python),
    ]
    for label, work in backgrounds:
        stop.clear()
        thread = threading.Thread(target=work) if work else None
        if thread:
            thread.start()
            time.sleep(0.5)
        for _ in range(10):
            policy.act(obs, hidden, starts)
        start = time.perf_counter()
        for _ in range(calls):
            policy.act(obs, hidden, starts)
        rows[label] = 1e3 * (time.perf_counter() - start) / calls
        stop.set()
        if thread:
            thread.join()
    return rows


def env_threads(steps: int = 800) -> dict[str, float]:
    """Env steps/s (16 envs, random actions) on 1 and 2 avsim worker threads (fresh processes)."""
    out = {}
    for threads in (1, 2):
        probe = [sys.executable, __file__, "--env-probe", str(steps)]
        env = {**os.environ, "RAYON_NUM_THREADS": str(threads)}
        out[f"{threads} thread(s)"] = float(
            subprocess.run(probe, capture_output=True, text=True, check=True, env=env).stdout.split()[-1]
        )
    return out


def env_steps_per_second(steps: int) -> float:
    """Steps/s of the cpu-default env under random actions after 200 warm-up steps."""
    from dmtf.envs import make_vector_env

    cfg = C.preset("cpu-default")
    env = make_vector_env(cfg, rank=0, extra={"goal_info": True})
    env.reset(seed=0)
    rng = np.random.default_rng(0)
    for _ in range(200):
        env.step(rng.integers(0, 4, env.num_envs))
    start = time.perf_counter()
    for _ in range(steps):
        env.step(rng.integers(0, 4, env.num_envs))
    rate = env.num_envs * steps / (time.perf_counter() - start)
    env.close()
    return rate


def main() -> None:
    parser = argparse.ArgumentParser(
        description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter
    )
    parser.add_argument("--json", type=Path, help="also write the results as JSON here")
    parser.add_argument("--matmul-probe", action="store_true", help=argparse.SUPPRESS)
    parser.add_argument("--env-probe", type=int, help=argparse.SUPPRESS)
    args = parser.parse_args()
    if args.matmul_probe:
        print(matmul_gflops())
        return
    if args.env_probe:
        print(env_steps_per_second(args.env_probe))
        return
    print(f"load average at start: {os.getloadavg()}")
    results = {
        "dense_math_gflops": dense_math_side_by_side(),
        "act_ms_per_call": acting_beside_other_work(C.preset("cpu-default")),
        "env_steps_per_s": env_threads(),
    }
    for section, rows in results.items():
        print(section)
        for label, value in rows.items():
            print(f"  {label:40s} {value:10.2f}")
    if args.json:
        args.json.parent.mkdir(parents=True, exist_ok=True)
        args.json.write_text(json.dumps(results, indent=2))


if __name__ == "__main__":
    main()
