"""Atomic checkpoints that load with ``torch.load(weights_only=True)``.

A checkpoint is a dict ``{format, state_dict, optimizer, config, step, update, rng, extra}``:
``config`` is the plain-dict :meth:`Config.to_dict`, ``step`` the environment frames done so far,
``update`` the PPO updates done, ``rng`` the torch / CUDA / numpy / python generator states as tensors
and plain numbers, ``extra`` other training state in plain types (e.g. the curriculum's stage).
"""

from __future__ import annotations

import os
import random
import tempfile
from pathlib import Path
from typing import Any

import numpy as np
import torch
from gymnasium import error as gym_error

FORMAT = "dmtf-checkpoint-v2"
"""Value of the ``format`` key; other values are rejected."""
REQUIRED = ("format", "state_dict", "optimizer", "config", "step", "update", "rng")


class CheckpointError(ValueError):
    """A checkpoint is missing, corrupted, or does not match the requested model."""


USER_ERRORS = (ValueError, OSError, RuntimeError, ImportError, gym_error.Error)
"""What the CLIs report as ``error: ...`` with exit status 2 (bad config, files, env, checkpoint)."""


def rng_state() -> dict[str, Any]:
    """All RNG states as tensors / plain types (weights_only-safe)."""
    kind, keys, pos, has_gauss, cached = np.random.get_state()  # noqa: NPY002 (global RNG)
    version, internal, gauss_next = random.getstate()
    state: dict[str, Any] = {
        "torch": torch.get_rng_state(),
        "numpy": {
            "kind": str(kind),
            "keys": torch.from_numpy(np.asarray(keys, np.int64)),
            "pos": int(pos),
            "has_gauss": int(has_gauss),
            "cached_gaussian": float(cached),
        },
        "python": {
            "version": int(version),
            "internal": torch.tensor(internal, dtype=torch.int64),
            "gauss_next": gauss_next,
        },
    }
    if torch.cuda.is_available():
        state["cuda"] = torch.cuda.get_rng_state_all()
    return state


def set_rng_state(state: dict[str, Any]) -> None:
    """Restore what :func:`rng_state` saved."""
    torch.set_rng_state(state["torch"])
    n = state["numpy"]
    np.random.set_state(  # noqa: NPY002
        (n["kind"], n["keys"].numpy().astype(np.uint32), n["pos"], n["has_gauss"], n["cached_gaussian"])
    )
    p = state["python"]
    random.setstate((p["version"], tuple(int(x) for x in p["internal"].tolist()), p["gauss_next"]))
    if "cuda" in state and torch.cuda.is_available():
        torch.cuda.set_rng_state_all(state["cuda"])


def save_checkpoint(
    path: str | Path,
    *,
    state_dict: dict,
    optimizer: dict,
    config: dict,
    step: int,
    update: int,
    extra: dict | None = None,
) -> Path:
    """Write atomically: a temp file in the same folder, fsync, then ``os.replace``."""
    path = Path(path)
    payload = {
        "format": FORMAT,
        "state_dict": state_dict,
        "optimizer": optimizer,
        "config": config,
        "step": int(step),
        "update": int(update),
        "rng": rng_state(),
        "extra": extra or {},
    }
    fd, tmp = tempfile.mkstemp(prefix=f".{path.name}.", suffix=".tmp", dir=path.parent)
    try:
        with os.fdopen(fd, "wb") as f:
            torch.save(payload, f)
            f.flush()
            os.fsync(f.fileno())
        os.replace(tmp, path)
    except BaseException:
        Path(tmp).unlink(missing_ok=True)
        raise
    return path


def load_checkpoint(path: str | Path, map_location: str | torch.device = "cpu") -> dict[str, Any]:
    """Load with ``weights_only=True`` and check the layout; raises :class:`CheckpointError`."""
    path = Path(path)
    if not path.is_file():
        raise CheckpointError(f"checkpoint {str(path)!r} does not exist")
    try:
        ck = torch.load(path, map_location=map_location, weights_only=True)
    except Exception as exc:  # torch raises many types for truncated / foreign files
        raise CheckpointError(
            f"checkpoint {str(path)!r} is corrupted or not a dmtf checkpoint: "
            f"{type(exc).__name__}: {str(exc)[:200]}"
        ) from None
    if not isinstance(ck, dict) or any(k not in ck for k in REQUIRED):
        missing = [k for k in REQUIRED if not isinstance(ck, dict) or k not in ck]
        raise CheckpointError(f"checkpoint {str(path)!r} lacks keys {missing}")
    if ck["format"] != FORMAT:
        raise CheckpointError(f"checkpoint {str(path)!r} has format {ck['format']!r}, expected {FORMAT!r}")
    return ck


def load_policy_state(policy: torch.nn.Module, ck: dict[str, Any], path: str | Path = "checkpoint") -> None:
    """``policy.load_state_dict`` with a clear error naming the checkpoint's model variant on mismatch."""
    try:
        policy.load_state_dict(ck["state_dict"], strict=True)
    except RuntimeError as exc:
        model = ck.get("config", {}).get("model", {})
        raise CheckpointError(
            f"checkpoint {str(path)!r} (variant {model.get('variant')!r}) does not match "
            f"the model: {str(exc).splitlines()[0][:300]}"
        ) from None
