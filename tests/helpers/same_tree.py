"""Comparing what two envs return: nested dicts of arrays, object arrays of per-env dicts, None."""

from __future__ import annotations

from typing import Any

import numpy as np


def assert_same_tree(a: Any, b: Any, *, exact: bool, path: str = "") -> None:
    """``a`` and ``b`` have the same keys, shapes, dtypes and values (bit for bit with ``exact``,
    else within 1e-6); ``path`` names where they differ."""
    if isinstance(a, dict):
        assert set(a) == set(b), f"{path}: keys {sorted(a)} vs {sorted(b)}"
        for k in a:
            assert_same_tree(a[k], b[k], exact=exact, path=f"{path}.{k}")
    elif isinstance(a, np.ndarray) and a.dtype == object:
        assert a.shape == b.shape, path
        for i, (x, y) in enumerate(zip(a, b, strict=True)):
            assert_same_tree(x, y, exact=exact, path=f"{path}[{i}]")
    elif a is None or b is None:
        assert a is None and b is None, path
    else:
        if exact:
            np.testing.assert_array_equal(np.asarray(a), np.asarray(b), err_msg=path)
        else:
            np.testing.assert_allclose(np.asarray(a), np.asarray(b), rtol=1e-6, atol=1e-6, err_msg=path)
        dtypes = (np.asarray(a).dtype, np.asarray(b).dtype)
        assert dtypes[0] == dtypes[1], f"{path}: {dtypes[0]} vs {dtypes[1]}"
