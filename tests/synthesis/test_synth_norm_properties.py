"""Property-based tests of the system norms against independent references (issue 15).

Systems come from ``norm_references.random_system``: hypothesis draws the family, the shape
(n <= 6, up to 4 x 4, SISO / SIMO / MISO included), the spectral radius, D = 0 or not and the
seed of every entry; ``derandomize=True`` makes the run the same every time. The default run
checks well over 1000 systems; ``pytest -m slow`` checks five times as many.
"""

from __future__ import annotations

import functools
import math
from collections.abc import Callable

import numpy as np
import pytest
from hypothesis import HealthCheck, Phase, given, settings
from hypothesis import strategies as st
from norm_references import FAMILIES, WorstCaseSpectrum, h2_by_impulse_response, hinf_by_sweep, random_system, sigma_max

from synthesis.sysnorm import (
    StateSpace,
    anisotropic_norm,
    h2_norm,
    hinf_norm,
    mean_anisotropy,
    riccati_disagrees,
    worst_case_filter,
)


def systems(families: tuple[str, ...] = FAMILIES, radius: tuple[float, float] = (0.3, 0.99)
            ) -> st.SearchStrategy[StateSpace]:
    return st.builds(random_system, family=st.sampled_from(families), n=st.integers(1, 6),
                     m=st.integers(1, 4), p=st.integers(1, 4),
                     radius=st.floats(*radius), feedthrough=st.booleans(),
                     seed=st.integers(0, 2 ** 32 - 1))


def runs(examples: int, **strategies: st.SearchStrategy) -> Callable:
    """The property as two tests: ``examples`` draws in the default run, 5 x as many under
    ``-m slow``; fixed draws (derandomize), no example database, no shrinking (a failure
    reports the drawn family, shape and seed, which rebuild the system exactly)."""
    def decorate(check: Callable) -> tuple[Callable, Callable]:
        def variant(count: int) -> Callable:
            @functools.wraps(check)
            def test(**kwargs: object) -> None:
                check(**kwargs)
            return settings(max_examples=count, derandomize=True, database=None, deadline=None,
                            phases=(Phase.explicit, Phase.generate),
                            suppress_health_check=[HealthCheck.too_slow])(
                given(**strategies)(test))
        return variant(examples), pytest.mark.slow(variant(5 * examples))
    return decorate


def relative(value: float, reference: float) -> float:
    return abs(value - reference) / reference


# --- H-infinity ----------------------------------------------------------------------------

# sigma_max(theta) itself is only known to ~1e-16 times the condition number of
# e^{j theta} I - A: up to ~1e-9 relative next to poles 1e-5 from the circle ('damped')
SWEEP_AGREEMENT = {"random": 1e-10, "edge": 1e-10, "damped": 1e-8}
# the bounded-real Riccati test resolves the norm to ~1e-9 on the 'random' family; on the
# other two (poles 0.95-0.999 in a non-normal basis, or 1e-5 from the circle) its DARE often
# has no solution it accepts at any level (hinf_norm_riccati then diverges): a verification
# cross-check fails there, loudly
RICCATI_AGREEMENT = 1e-8


def _hinf_property(data: st.DataObject) -> None:
    family = data.draw(st.sampled_from(FAMILIES), label="family")
    sys = data.draw(systems((family,)), label="system")
    value, theta = hinf_norm(sys)
    assert sigma_max(sys, theta)[0] == pytest.approx(value, rel=1e-12)   # attained there
    sweep, where = hinf_by_sweep(sys)
    # no higher value anywhere (the value itself is attained); and, but for peaks sharper
    # than the sweep's Brent refinement resolves ('damped'), the sweep finds this one
    assert sweep <= value * (1.0 + SWEEP_AGREEMENT[family]), (value, sweep, theta, where)
    assert family == "damped" or relative(value, sweep) <= SWEEP_AGREEMENT[family]
    if family == "random":
        assert riccati_disagrees(sys, value, RICCATI_AGREEMENT) is None


test_hinf_matches_sweep_and_riccati, test_hinf_matches_sweep_and_riccati_slow = \
    runs(1000, data=st.data())(_hinf_property)


@pytest.mark.parametrize("pole", [0.9, -0.9, 0.999, -0.999])
@pytest.mark.parametrize("feedthrough", [0.0, 0.7, -3.0])
def test_hinf_peak_exactly_at_zero_or_pi(pole: float, feedthrough: float) -> None:
    """F = d + 1/(z - p) maps the circle onto a circle symmetric about the real axis: |F|
    peaks at theta = 0 or pi, where F = d + 1/(1 - p) or d - 1/(1 + p)."""
    sys = StateSpace(np.array([[pole]]), np.ones((1, 1)), np.ones((1, 1)),
                     np.array([[feedthrough]]))
    ends = {0.0: abs(feedthrough + 1.0 / (1.0 - pole)),
            math.pi: abs(feedthrough - 1.0 / (1.0 + pole))}
    peak = max(ends, key=ends.get)
    value, theta = hinf_norm(sys)
    assert value == pytest.approx(ends[peak], rel=1e-13)
    assert theta == peak


# (family, n, m, p, radius, feedthrough, seed) where the bilinear Hamiltonian found no crossing
# at gamma = sigma(pi) and returned sigma(pi): 24.6 % low (SIMO) and 7.0 % low (MISO, D != 0)
MISSED_BEFORE = [("random", 2, 1, 2, 0.9585948077945248, False, 612258289),
                 ("random", 2, 2, 1, 0.6128374380148387, True, 1074417334)]


@pytest.mark.parametrize("case", MISSED_BEFORE, ids=["simo", "miso-d"])
def test_hinf_peak_between_last_crossing_and_nyquist(case: tuple) -> None:
    sys = random_system(*case)
    assert sigma_max(sys, math.pi)[0] > sigma_max(sys, 0.0)[0]   # the old starting point
    value, theta = hinf_norm(sys)
    sweep, where = hinf_by_sweep(sys, points=20001)
    assert value == pytest.approx(sweep, rel=1e-12)
    assert abs(theta - where) < 1e-4 and 1.0 < theta < 3.0
    assert value > 1.05 * sigma_max(sys, math.pi)[0]
    assert riccati_disagrees(sys, value, RICCATI_AGREEMENT) is None


# --- H2 ------------------------------------------------------------------------------------

def _h2_property(sys: StateSpace) -> None:
    assert h2_norm(sys) == pytest.approx(h2_by_impulse_response(sys), rel=1e-10)


test_h2_matches_impulse_response, test_h2_matches_impulse_response_slow = \
    runs(1000, sys=systems(("random", "edge")))(_h2_property)


# --- anisotropic norm ------------------------------------------------------------------------

# small and moderate levels: the quadrature of the worst-case spectrum needs ~1 / sqrt(1 - q
# ||F||_inf^2) points per peak width, so large levels are left to the limit checks below
LEVELS = (1e-3, 0.05, 0.3, 1.0)


def _anisotropic_property(sys: StateSpace, a: float) -> None:
    norm = anisotropic_norm(sys, a)
    reference, q = WorstCaseSpectrum(sys).norm(a)
    assert norm.resolved
    assert norm.value == pytest.approx(reference, rel=2e-9)
    assert norm.q == pytest.approx(q, rel=1e-6)


test_anisotropic_matches_quadrature, test_anisotropic_matches_quadrature_slow = \
    runs(200, sys=systems(("random",), radius=(0.3, 0.95)), a=st.sampled_from(LEVELS))(
        _anisotropic_property)


SWEEP_LEVELS = (0.0, 1e-6, 1e-3, 0.1, 0.5, 1.0, 2.0, 5.0, 10.0, 30.0, 100.0)


def _anisotropic_limits_property(sys: StateSpace) -> None:
    """||F||_0 = ||F||_2 / sqrt(m); nondecreasing in a; below ||F||_inf, approaching it."""
    hinf = hinf_norm(sys)[0]
    h2_scaled = h2_norm(sys) / math.sqrt(sys.m)
    results = [anisotropic_norm(sys, a) for a in SWEEP_LEVELS]
    assert results[0].value == pytest.approx(h2_scaled, rel=1e-14)
    # N(q) - N(0) = O(q) and A(q) = O(q^2): the norm leaves H2 / sqrt(m) like sqrt(a)
    rises = [anisotropic_norm(sys, a).value / h2_scaled - 1.0 for a in (1e-8, 1e-6)]
    assert 0.0 < rises[0] < rises[1]
    assert rises[1] / rises[0] == pytest.approx(10.0, rel=0.05)
    # nondecreasing, to the 1e-9 a resolved value means (AnisotropicNorm: the level is
    # resolved when A(q) = a is solved or the bracket is narrower than that)
    resolved = [r.value for r in results if r.resolved]
    assert all(b >= a * (1 - 1e-9) for a, b in zip(resolved, resolved[1:])), resolved
    lows = [r.interval[0] for r in results]
    for k, r in enumerate(results):
        low, high = r.interval
        assert low <= high <= hinf * (1 + 1e-12)
        assert high - low <= 1e-9 * low or not r.resolved
        # an unresolved level is an interval: ||F||_a >= ||F||_b >= low(b) for every b < a
        assert max(lows[:k + 1]) <= high * (1 + 1e-9), (k, lows, high)
    # approaching ||F||_inf: at a = 100 at most 1 % of the gap at a = 0 is left, or the level
    # is unresolved and its interval reaches ||F||_inf (next to a pole at 0.999 with m > p
    # the level solver stops resolving as early as a = 5, its lower bound 1 % below)
    gaps = [hinf - low for low in lows]
    assert gaps[-1] <= gaps[5] < gaps[0]
    if results[-1].resolved:
        assert gaps[-1] <= 1e-2 * gaps[0]
    else:
        assert results[-1].upper == pytest.approx(hinf, rel=1e-12)


test_anisotropic_limits, test_anisotropic_limits_slow = \
    runs(150, sys=systems(("random", "edge")))(_anisotropic_limits_property)


def _worst_case_filter_property(sys: StateSpace, a: float) -> None:
    """White noise through G has mean anisotropy a and power gain ||F||_a through F; where
    ||F||_a is not resolved there is no filter, and worst_case_filter says so."""
    norm = anisotropic_norm(sys, a)
    if not norm.resolved:
        with pytest.raises(ValueError, match=f"a: {a} is beyond the mean anisotropy"):
            worst_case_filter(sys, a)
        return
    G = worst_case_filter(sys, a)
    assert mean_anisotropy(G) == pytest.approx(a, rel=1e-7)
    assert h2_norm(sys.series(G)) / h2_norm(G) == pytest.approx(norm.value, rel=1e-8)


test_worst_case_filter, test_worst_case_filter_slow = \
    runs(100, sys=systems(("random", "edge"), radius=(0.3, 0.95)),
         a=st.sampled_from((0.05, 0.5, 2.0)))(_worst_case_filter_property)
