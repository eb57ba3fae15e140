"""Fixtures shared by the learner's tests: a small model, and a tiny run on the fake env."""

from __future__ import annotations

import pytest

import dmtf_fakes
from dmtf.config import ModelConfig


@pytest.fixture
def small_model() -> ModelConfig:
    """A DMTF one encoder and one decoder layer deep, 32 wide: builds and steps in milliseconds."""
    return ModelConfig(
        hidden_size=32,
        feature_size=32,
        d_model=32,
        num_heads=2,
        ff_dim=48,
        num_encoder_layers=1,
        num_decoder_layers=1,
    )


@pytest.fixture
def fake_env_id() -> str:
    """The numpy fake of avsim's vector env (``tests/helpers/dmtf_fakes.py``)."""
    return dmtf_fakes.FAKE_ENV_ID


@pytest.fixture
def tiny_run(fake_env_id: str) -> list[str]:
    """``--set`` overrides for a run in seconds: the fake env at 36 px (the smallest the AV-Nav visual
    CNN takes), a narrow model, one torch thread, no progress bar."""
    return [
        "env.width=36",
        "env.height=36",
        "model.d_model=32",
        "model.ff_dim=64",
        "model.hidden_size=64",
        "model.feature_size=64",
        "train.progress=false",
        "train.torch_threads=1",
        f"env.id={fake_env_id}",
    ]
