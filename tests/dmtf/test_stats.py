"""dmtf.stats against scipy's references and analytic cases."""

from __future__ import annotations

import math

import numpy as np
import pytest
from scipy import stats as scipy_stats

from dmtf.stats import holm, paired_bootstrap, t_half_width, wilson_interval


@pytest.mark.parametrize(("k", "n"), [(0, 100), (100, 100), (37, 100), (185, 1000), (1, 3)])
def test_wilson_matches_scipy_and_never_collapses(k: int, n: int) -> None:
    low, high = wilson_interval(k, n)
    ref = scipy_stats.binomtest(k, n).proportion_ci(confidence_level=0.95, method="wilson")
    assert (low, high) == pytest.approx((ref.low, ref.high), abs=1e-12)
    assert high - low > 0.0, "an interval of width 0 at SR 0 or 1 is the normal approximation's flaw"
    assert 0.0 <= low <= k / n <= high <= 1.0


def test_wilson_rejects_impossible_counts() -> None:
    with pytest.raises(ValueError, match="successes = 5"):
        wilson_interval(5, 4)


@pytest.mark.parametrize("seeds", [2, 3, 5, 7, 11])
def test_t_half_width_uses_the_exact_quantile_for_any_seed_count(seeds: int) -> None:
    x = np.linspace(0.2, 0.8, seeds)
    expected = scipy_stats.t.ppf(0.975, seeds - 1) * x.std(ddof=1) / math.sqrt(seeds)
    assert t_half_width(x) == pytest.approx(expected)
    assert t_half_width([0.5]) == 0.0


def test_holm_matches_the_textbook_example() -> None:
    # Holm (1979): sorted p 0.01, 0.04, 0.03, 0.005 → ×4, ×3, ×2, ×1 in sorted order, kept monotone.
    assert holm([0.01, 0.04, 0.03, 0.005]) == pytest.approx([0.03, 0.06, 0.06, 0.02])
    assert holm([0.9, 0.8]) == pytest.approx([1.0, 1.0])  # 2 × 0.8 is capped at 1, and 0.9 ≤ it


def test_paired_bootstrap_tells_a_real_difference_from_none() -> None:
    rng = np.random.default_rng(0)
    episodes = rng.random((3, 400))
    same = paired_bootstrap(episodes, episodes.copy(), resamples=2000)
    assert same["difference"] == 0.0 and same["p"] == 1.0
    better = (episodes < 0.7).astype(float)
    worse = (episodes < 0.5).astype(float)
    result = paired_bootstrap(better, worse, resamples=2000)
    assert result["difference"] == pytest.approx(better.mean() - worse.mean())
    assert result["p"] < 0.01 and result["low"] > 0
    noisy = paired_bootstrap(rng.random((3, 400)), rng.random((3, 400)), resamples=2000)
    assert noisy["p"] > 0.05
    with pytest.raises(ValueError, match="shape"):
        paired_bootstrap(np.zeros((3, 4)), np.zeros((2, 4)))
