"""Shaping filters of prescribed mean anisotropy, against closed forms and two other methods."""

from __future__ import annotations

import math

import numpy as np
import pytest
from test_synth_sysnorm import spectral_mean_anisotropy

from synthesis.plant import paper_plant
from synthesis.shaping import (
    U_MAX,
    ShapingFilter,
    anisotropic_filter,
    random_shape,
    reachable_level,
    white_filter,
    worst_case_disturbance,
)
from synthesis.statefbk import closed_loop, h2_design
from synthesis.sysnorm import StateSpace, anisotropic_norm, h2_norm, mean_anisotropy

ONE = np.ones((1, 1))


def same(f: ShapingFilter, g: ShapingFilter) -> bool:
    """Equal kind, levels and matrices (StateSpace holds arrays: no == of its own)."""
    return (f.kind, f.level, f.mean_anisotropy, f.parameter, f.filter.dt) == (
        g.kind, g.level, g.mean_anisotropy, g.parameter, g.filter.dt) and all(
        np.array_equal(getattr(f.filter, name), getattr(g.filter, name)) for name in "ABCD")


def moving_average(zero: float, gain: float = 1.0) -> StateSpace:
    """gain (1 - zero z^-1): pole at 0, zero at `zero`."""
    return StateSpace(0 * ONE, ONE, -zero * gain * ONE, gain * ONE)


@pytest.mark.parametrize("m", [1, 3, 6])
@pytest.mark.parametrize("order", [1, 2, 3])
@pytest.mark.parametrize("level", [0.05, 0.25, 1.0, 3.0])
def test_level_is_exact_by_three_methods(m: int, order: int, level: float) -> None:
    f = anisotropic_filter(level, m, rng=np.random.default_rng(10 * m + order), order=order)
    G = f.filter
    assert f.kind == "anisotropic" and f.level == level and f.channels == m
    # the solver's closed form (m/2) ln(||G||^2 / m) vs the innovations Riccati ...
    assert f.mean_anisotropy == pytest.approx(level, rel=1e-10)
    # ... vs the spectral formula by quadrature (THEORY), independent of both
    assert spectral_mean_anisotropy(G) == pytest.approx(level, rel=1e-6)
    assert h2_norm(G) ** 2 == pytest.approx(m, rel=1e-12)          # unit power
    assert 0.0 < f.parameter < U_MAX
    assert G.spectral_radius <= f.parameter * (1 + 1e-12)            # poles within radius u


def test_scalar_ar1_parameter_matches_closed_form() -> None:
    # an AR(1) of pole u: A = -1/2 ln(1 - u^2), so u = sqrt(1 - e^{-2A})
    for level in (0.01, 0.3, 2.0, 8.0):
        f = anisotropic_filter(level, 1, rng=np.random.default_rng(0), order=1)
        assert f.parameter == pytest.approx(math.sqrt(-math.expm1(-2 * level)), rel=1e-12)
        assert abs(f.filter.poles[0]) == pytest.approx(f.parameter, rel=1e-12)


def test_level_grows_with_the_parameter_for_one_shape() -> None:
    shape = random_shape(4, np.random.default_rng(3), order=2)
    levels = [0.01, 0.1, 0.5, 1.0, 2.0, 5.0]
    parameters = [anisotropic_filter(level, shape=shape).parameter for level in levels]
    assert all(b > a for a, b in zip(parameters, parameters[1:]))


def test_zero_level_is_white() -> None:
    f = anisotropic_filter(0.0, 3, rng=np.random.default_rng(0))
    assert f.kind == "white" and f.mean_anisotropy == 0.0
    assert f.filter.n == 0 and np.array_equal(f.filter.D, np.eye(3))
    assert same(white_filter(3), f)


def test_same_seed_same_filter_other_seed_other_shape() -> None:
    a = anisotropic_filter(0.5, 2, rng=np.random.default_rng(7))
    b = anisotropic_filter(0.5, 2, rng=np.random.default_rng(7))
    c = anisotropic_filter(0.5, 2, rng=np.random.default_rng(8))
    assert np.array_equal(a.filter.A, b.filter.A) and np.array_equal(a.filter.C, b.filter.C)
    assert not np.allclose(a.filter.A, c.filter.A)


def test_given_shape_zero_limited_range_closed_form() -> None:
    # 1 - 0.9 z^-1 scales to 1 - u z^-1: A(u) = 1/2 ln(1 + u^2), at most 1/2 ln 2 as u -> 1
    shape = moving_average(0.9, gain=2.0)  # feedthrough 2: normalised to 1
    f = anisotropic_filter(0.2, shape=shape)
    assert f.parameter == pytest.approx(math.sqrt(math.expm1(0.4)), rel=1e-12)
    assert f.mean_anisotropy == pytest.approx(0.2, rel=1e-10)
    top = 0.5 * math.log1p(U_MAX ** 2)
    assert reachable_level(shape) == pytest.approx(top, rel=1e-12)
    with pytest.raises(ValueError, match=r"level: 0.4 is outside the range \[0, 0.346574\]"):
        anisotropic_filter(0.4, shape=shape)


def test_random_shapes_reach_high_levels() -> None:
    assert reachable_level(random_shape(1, np.random.default_rng(0), order=1)) == pytest.approx(
        -0.5 * math.log(-math.expm1(2 * math.log(U_MAX))), rel=1e-9)
    assert reachable_level(random_shape(6, np.random.default_rng(0))) > 20.0


@pytest.mark.parametrize("kwargs, message", [
    ({"level": -0.1, "m": 2, "rng": np.random.default_rng(0)}, "level: mean anisotropy must be"),
    ({"level": math.nan, "m": 2, "rng": np.random.default_rng(0)}, "level: mean anisotropy"),
    ({"level": 0.1, "m": 2}, "m, rng: a random shape needs"),
    ({"level": 0.1, "m": 0, "rng": np.random.default_rng(0)}, "m: number of channels"),
    ({"level": 0.1, "m": 2, "rng": np.random.default_rng(0), "order": 0}, "order: must be"),
    ({"level": 0.1, "m": 2, "shape": moving_average(0.5)}, "m: 2 disagrees"),
    ({"level": 0.1, "shape": StateSpace(0 * ONE, np.ones((1, 2)), ONE, np.ones((1, 2)))},
     "shape: must be square"),
    ({"level": 0.1, "shape": moving_average(1.5)}, "shape: must be minimum phase"),
    ({"level": 0.1, "shape": StateSpace(1.2 * ONE, ONE, ONE, ONE)},
     r"shape: poles must lie in the closed unit disc \(largest radius 1.2"),
    ({"level": 0.1, "shape": StateSpace(0 * ONE, ONE, ONE, 0 * ONE)},
     "shape: feedthrough D must be invertible"),
    ({"level": 0.1, "shape": StateSpace(np.zeros((0, 0)), np.zeros((0, 1)), np.zeros((1, 0)),
                                        ONE)}, r"reachable range is \[0, 0\]"),
    ({"level": 0.1, "shape": moving_average(0.0)}, "all poles and zeros lie at the origin"),
])
def test_bad_input_is_rejected(kwargs: dict, message: str) -> None:
    with pytest.raises(ValueError, match=message):
        anisotropic_filter(**kwargs)


@pytest.mark.parametrize("a", [0.05, 0.25, 2.0])
def test_worst_case_disturbance_attains_the_norm(a: float) -> None:
    plant = paper_plant()
    loop = closed_loop(plant, h2_design(plant).Kx)
    f = worst_case_disturbance(loop, a)
    assert f.kind == "worst-case" and f.parameter is None
    assert f.mean_anisotropy == pytest.approx(a, rel=1e-8)
    assert h2_norm(f.filter) ** 2 == pytest.approx(6.0, rel=1e-12)
    gain = h2_norm(loop.series(f.filter)) / h2_norm(f.filter)
    assert gain == pytest.approx(anisotropic_norm(loop, a).value, rel=1e-8)
    assert mean_anisotropy(f.filter) == f.mean_anisotropy
    assert same(worst_case_disturbance(loop, 0.0), white_filter(6, plant.Ts))
