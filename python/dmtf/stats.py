"""Statistics of evaluations: intervals for one agent, paired tests between two on the same episodes.

- Success rates get Wilson score intervals (they stay inside [0, 1] and do not collapse to ± 0 at
  SR 0 or 1, as the normal approximation does).
- Means over seeds get Student-t intervals with the exact quantile for any number of seeds (scipy).
- Two variants evaluated on the same fixed episodes with the same seeds are compared by a paired
  bootstrap over seeds and episodes, and a family of such comparisons is Holm-adjusted.
"""

from __future__ import annotations

import math
from collections.abc import Sequence

import numpy as np
from scipy import stats as scipy_stats

CONFIDENCE = 0.95
"""Coverage of every interval reported."""


def wilson_interval(successes: int, n: int, confidence: float = CONFIDENCE) -> tuple[float, float]:
    """Wilson score interval of a success rate ``successes / n``; (0, 1) when ``n`` is 0."""
    if n <= 0:
        return 0.0, 1.0
    if not 0 <= successes <= n:
        raise ValueError(f"successes = {successes} must lie in [0, n = {n}]")
    z = float(scipy_stats.norm.ppf(0.5 + confidence / 2))
    p = successes / n
    centre = (p + z * z / (2 * n)) / (1 + z * z / n)
    half = z * math.sqrt(p * (1 - p) / n + z * z / (4 * n * n)) / (1 + z * z / n)
    # At 0 or n successes the bound is exactly 0 or 1; the formula leaves float rounding there.
    low = 0.0 if successes == 0 else max(0.0, centre - half)
    high = 1.0 if successes == n else min(1.0, centre + half)
    return low, high


def t_half_width(values: Sequence[float], confidence: float = CONFIDENCE) -> float:
    """Half-width of the Student-t interval of the mean of ``values`` (0 for fewer than two)."""
    x = np.asarray(values, np.float64)
    if x.size < 2:
        return 0.0
    quantile = float(scipy_stats.t.ppf(0.5 + confidence / 2, df=x.size - 1))
    return quantile * float(x.std(ddof=1)) / math.sqrt(x.size)


def paired_bootstrap(
    a: np.ndarray, b: np.ndarray, *, resamples: int = 10_000, seed: int = 0
) -> dict[str, float]:
    """Whether variant ``a`` beats ``b`` on a per-episode metric, both shaped (seeds, episodes):
    row ``s`` of each is seed ``s`` (one trained model) on the same fixed episodes.

    The difference ``a − b`` is resampled over seeds and over episodes (both with replacement, a
    two-level bootstrap), so the test accounts for training-seed and episode variance together.
    Returns the mean difference, its percentile interval and the two-sided p-value (twice the share
    of resampled means on the far side of 0, at most 1; never below 1 / (resamples + 1))."""
    a, b = np.asarray(a, np.float64), np.asarray(b, np.float64)
    if a.shape != b.shape or a.ndim != 2 or a.size == 0:
        raise ValueError(
            f"a and b must be (seeds, episodes) arrays of one shape; got {a.shape} and {b.shape}"
        )
    diff = a - b
    seeds, episodes = diff.shape
    rng = np.random.default_rng(seed)
    means = np.empty(resamples)
    for r in range(resamples):
        rows = rng.integers(0, seeds, seeds)
        cols = rng.integers(0, episodes, episodes)
        means[r] = diff[np.ix_(rows, cols)].mean()
    observed = float(diff.mean())
    far = min((means <= 0).sum(), (means >= 0).sum())
    p = min(1.0, 2 * (far + 1) / (resamples + 1))
    low, high = np.quantile(means, [(1 - CONFIDENCE) / 2, (1 + CONFIDENCE) / 2])
    return {"difference": observed, "low": float(low), "high": float(high), "p": p}


def holm(pvalues: Sequence[float]) -> list[float]:
    """Holm–Bonferroni adjusted p-values, in the order given."""
    p = np.asarray(pvalues, np.float64)
    order = np.argsort(p, kind="stable")
    m = p.size
    adjusted = np.empty(m)
    running = 0.0
    for rank, i in enumerate(order):
        running = max(running, min(1.0, (m - rank) * p[i]))
        adjusted[i] = running
    return adjusted.tolist()
