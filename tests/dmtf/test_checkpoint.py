"""Checkpoints: round trip restores identical outputs and RNG streams; corrupted / mismatched → errors."""
# ruff: noqa: NPY002  (these tests check that the legacy global numpy RNG state is saved and restored)

import random
from pathlib import Path

import numpy as np
import pytest
import torch

from dmtf.checkpoint import (
    CheckpointError,
    load_checkpoint,
    load_policy_state,
    save_checkpoint,
    set_rng_state,
)
from dmtf.config import ModelConfig, preset
from dmtf.models import ObsSpec, build_policy

torch.set_num_threads(1)

SPEC = ObsSpec(("depth", "spectrogram"), 48, 48, 65, 26)


def _obs(n: int) -> dict[str, torch.Tensor]:
    g = torch.Generator().manual_seed(5)
    return {
        "depth": torch.rand(n, 48, 48, 1, generator=g),
        "spectrogram": torch.rand(n, 65, 26, 2, generator=g),
    }


def _trained_policy_and_optimizer(model: ModelConfig, variant: str = "dmtf"):
    torch.manual_seed(0)
    policy = build_policy(variant, SPEC, model, num_actions=4)
    opt = torch.optim.Adam(policy.parameters(), lr=1e-3, eps=1e-5)
    obs = {k: v.unsqueeze(0) for k, v in _obs(3).items()}
    for _ in range(2):  # give Adam some state
        lp, v, *_ = policy.evaluate_actions(
            obs, policy.initial_hidden(3), torch.ones(1, 3), torch.ones(1, 3).long()
        )
        opt.zero_grad()
        (v.pow(2).mean() - lp.mean()).backward()
        opt.step()
    return policy, opt


def test_round_trip_restores_identical_outputs_optimizer_and_rng(
    tmp_path: Path, small_model: ModelConfig
) -> None:
    policy, opt = _trained_policy_and_optimizer(small_model)
    cfg = preset("cpu-default").to_dict()
    random.seed(1)
    np.random.seed(2)
    torch.manual_seed(3)
    path = save_checkpoint(
        tmp_path / "ck.pt",
        state_dict=policy.state_dict(),
        optimizer=opt.state_dict(),
        config=cfg,
        step=1234,
        update=7,
    )
    after_save = (random.random(), np.random.rand(), torch.rand(1).item())
    assert not list(tmp_path.glob("*.tmp")), "the temporary file must be renamed away"
    ck = load_checkpoint(path)  # weights_only=True inside
    assert ck["step"] == 1234 and ck["update"] == 7 and ck["config"] == cfg
    restored = build_policy("dmtf", SPEC, small_model, num_actions=4)
    load_policy_state(restored, ck)
    opt2 = torch.optim.Adam(restored.parameters(), lr=1e-3, eps=1e-5)
    opt2.load_state_dict(ck["optimizer"])
    obs, hidden = _obs(4), torch.randn(1, 4, 32)
    starts = torch.zeros(4)
    for a, b in zip(
        policy.act(obs, hidden, starts, True), restored.act(obs, hidden, starts, True), strict=True
    ):
        assert torch.equal(a, b)
    s1, s2 = opt.state_dict()["state"], opt2.state_dict()["state"]
    assert all(torch.equal(s1[k]["exp_avg_sq"], s2[k]["exp_avg_sq"]) for k in s1)
    random.random(), np.random.rand(), torch.rand(1)  # move the streams on, then restore them
    set_rng_state(ck["rng"])
    assert (random.random(), np.random.rand(), torch.rand(1).item()) == after_save


def test_corrupted_checkpoint_is_a_clear_error(tmp_path: Path, small_model: ModelConfig) -> None:
    policy, opt = _trained_policy_and_optimizer(small_model)
    path = save_checkpoint(
        tmp_path / "ck.pt",
        state_dict=policy.state_dict(),
        optimizer=opt.state_dict(),
        config={},
        step=0,
        update=0,
    )
    data = path.read_bytes()
    path.write_bytes(data[: len(data) // 2])
    with pytest.raises(CheckpointError, match="corrupted or not a dmtf checkpoint"):
        load_checkpoint(path)
    (tmp_path / "junk.pt").write_bytes(b"not a checkpoint at all")
    with pytest.raises(CheckpointError, match=r"junk\.pt"):
        load_checkpoint(tmp_path / "junk.pt")
    torch.save({"state_dict": {}}, tmp_path / "partial.pt")
    with pytest.raises(CheckpointError, match="lacks keys"):
        load_checkpoint(tmp_path / "partial.pt")
    with pytest.raises(CheckpointError, match="does not exist"):
        load_checkpoint(tmp_path / "missing.pt")


def test_checkpoint_of_another_variant_is_rejected(tmp_path: Path, small_model: ModelConfig) -> None:
    policy, opt = _trained_policy_and_optimizer(small_model, "av-nav")
    path = save_checkpoint(
        tmp_path / "ck.pt",
        state_dict=policy.state_dict(),
        optimizer=opt.state_dict(),
        config={"model": {"variant": "av-nav"}},
        step=0,
        update=0,
    )
    with pytest.raises(CheckpointError, match=r"variant 'av-nav'.*does not match"):
        load_policy_state(build_policy("dmtf", SPEC, small_model, num_actions=4), load_checkpoint(path), path)
