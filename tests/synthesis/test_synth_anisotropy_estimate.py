"""The spectral estimate of mean anisotropy against the exact level of generated sequences."""

from __future__ import annotations

import math

import numpy as np
import pytest
from scipy.special import digamma

from synthesis.anisotropy_estimate import default_segment, estimate_mean_anisotropy
from synthesis.sampling import sample
from synthesis.shaping import anisotropic_filter

N = 200_000
# (channels, shape order, level): levels up to where 2e5 samples resolve 0.02 (module
# docstring of the estimator: for one channel the error grows with the correlation time)
CASES = ([(1, order, level) for order in (1, 2) for level in (0.1, 0.25, 0.5)]
         + [(6, order, level) for order in (1, 2) for level in (0.1, 0.5, 1.0, 2.0)])


@pytest.mark.parametrize("m, order, level", CASES)
def test_estimate_within_002_of_the_exact_level(m: int, order: int, level: float) -> None:
    f = anisotropic_filter(level, m, rng=np.random.default_rng(100 * m + order), order=order)
    w = sample(f.filter, N, np.random.default_rng(7))
    estimate = estimate_mean_anisotropy(w)
    assert estimate.segment == default_segment(N) == 4096
    assert abs(estimate.value - f.mean_anisotropy) < 0.02


def test_white_is_zero_and_scale_does_not_matter() -> None:
    w = np.random.default_rng(0).standard_normal((N, 6))
    estimate = estimate_mean_anisotropy(w)
    assert abs(estimate.value) < 0.005
    scaled = estimate_mean_anisotropy(3.0 * w + 5.0)  # scale and mean do not matter
    assert scaled.value == pytest.approx(estimate.value, abs=1e-10)


def test_log_bias_correction_removes_the_wishart_bias() -> None:
    """Few segments (K = 39): the raw estimate of white noise is biased by -beta/2 > 0, the
    corrected one is not; averaged over 20 independent sequences."""
    raws, values = [], []
    for seed in range(20):
        e = estimate_mean_anisotropy(np.random.default_rng(seed).standard_normal((20_480, 6)),
                                     segment=1024)
        raws.append(e.raw)
        values.append(e.value)
    assert e.segments == 39 and 0.8 * 39 < e.effective_segments < 39
    beta = float(np.sum(digamma(e.effective_segments - np.arange(6)))) - 6 * math.log(
        e.effective_segments)
    assert e.bias_correction == pytest.approx(0.5 * beta, rel=1e-12)
    assert np.mean(raws) == pytest.approx(-0.5 * beta, rel=0.1)   # the bias it removes
    assert abs(np.mean(values)) < 0.1 * abs(0.5 * beta)


def test_default_segment_range() -> None:
    assert default_segment(100) == 16
    assert default_segment(10 ** 7) == 8192
    assert default_segment(64 * 1000) == 1024


@pytest.mark.parametrize("samples, segment, message", [
    (np.zeros((0, 2)), None, "samples: must be a non-empty"),
    (np.full((1000, 2), np.nan), None, "samples: entries must be finite"),
    (np.ones((1000, 2)), 15, "segment: must be an even integer"),
    (np.ones((1000, 2)), 400, r"segment: 400 must lie in \[4, 250\]"),
    (np.ones((1000, 2)), 2, r"segment: 2 must lie in \[4, 250\]"),
    (np.ones((1000, 8)), 250, "segment: 250 gives 7 segments, fewer than 2 m = 16 for 8"),
])
def test_bad_input_is_rejected(samples: np.ndarray, segment: int | None, message: str) -> None:
    with pytest.raises(ValueError, match=message):
        estimate_mean_anisotropy(samples, segment)


def test_dependent_channels_are_rejected() -> None:
    w = np.random.default_rng(0).standard_normal((4000, 1))
    with pytest.raises(ValueError, match="samples: the estimated spectral density is singular"):
        estimate_mean_anisotropy(np.hstack([w, 2 * w]))


@pytest.mark.slow
@pytest.mark.parametrize("m, level", [(1, 1.0), (6, 0.25), (6, 2.0)])
def test_estimate_error_over_seeds_at_1e6(m: int, level: float) -> None:
    """Ten shapes and sequences of 1e6 samples: every error below 0.01, their mean (the
    estimator's bias) below 0.005."""
    errors = []
    for seed in range(10):
        f = anisotropic_filter(level, m, rng=np.random.default_rng(seed))
        w = sample(f.filter, 1_000_000, np.random.default_rng(1000 + seed))
        errors.append(estimate_mean_anisotropy(w).value - f.mean_anisotropy)
    assert max(abs(e) for e in errors) < 0.01
    assert abs(float(np.mean(errors))) < 0.005
