"""DD-PPO: two gloo ranks under torchrun keep identical parameters through several updates."""

import json
import os
import subprocess
import sys
from pathlib import Path

import dmtf_fakes
from dmtf.checkpoint import load_checkpoint


def test_two_gloo_ranks_stay_in_sync(tmp_path: Path, tiny_run: list[str]) -> None:
    out = tmp_path / "ddppo"
    sets = [
        *tiny_run,
        "env.num_envs=2",
        "ppo.num_steps=8",
        "ppo.sequence_length=0",
        "ppo.num_minibatches=1",
        "train.eval_episodes=0",
        "ppo.lr=1e-3",
    ]
    cmd = [
        sys.executable,
        "-m",
        "torch.distributed.run",
        "--standalone",
        "--nproc_per_node=2",
        "-m",
        "dmtf.train",
        "--distributed",
        "--device",
        "cpu",
        "--total-steps",
        "96",
        "--out",
        str(out),
    ]
    cmd += [a for s in sets for a in ("--set", s)]
    env = {**os.environ, "PYTHONPATH": dmtf_fakes.child_pythonpath(), "OMP_NUM_THREADS": "1"}
    proc = subprocess.run(cmd, env=env, capture_output=True, text=True, timeout=300)
    assert proc.returncode == 0, proc.stdout[-2000:] + proc.stderr[-4000:]
    summary = json.loads((out / "summary.json").read_text())
    # 96 frames / (2 ranks × 2 envs × 8 steps) = 3 updates
    assert summary["world_size"] == 2 and summary["update"] == 3 and summary["step"] == 96
    digests = summary["parameter_digests"]
    assert len(digests) == 2 and digests[0] == digests[1], digests
    assert load_checkpoint(out / "checkpoint.pt")["update"] == 3
    assert summary["losses"]["grad_norm"] > 0
