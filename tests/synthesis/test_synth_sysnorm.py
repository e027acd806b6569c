"""System norms against the properties of docs/theory.md, on seeded random stable systems."""

from __future__ import annotations

import math

import numpy as np
import pytest

from synthesis.sysnorm import (
    StateSpace,
    anisotropic_norm,
    frequency_response,
    h2_norm,
    hinf_norm,
    hinf_norm_riccati,
    mean_anisotropy,
    worst_case_filter,
)

# (states, inputs, outputs, with feedthrough D, seed): MIMO and SISO
SIZES = [(6, 6, 7, False, 1), (4, 2, 3, True, 2), (3, 1, 1, True, 3), (5, 1, 1, False, 4),
         (2, 3, 2, False, 5)]


def random_stable(n: int, m: int, p: int, feedthrough: bool, seed: int,
                  radius: float = 0.9) -> StateSpace:
    rng = np.random.default_rng(seed)
    A = rng.standard_normal((n, n))
    A *= radius / np.abs(np.linalg.eigvals(A)).max()
    D = rng.standard_normal((p, m)) if feedthrough else np.zeros((p, m))
    return StateSpace(A, rng.standard_normal((n, m)), rng.standard_normal((p, n)), D)


def fir(seed: int = 6) -> StateSpace:
    """A finite impulse response (nilpotent, singular A): the Riccati solver's eigenvector
    path needs A^-1 and falls back to doubling."""
    rng = np.random.default_rng(seed)
    return StateSpace(np.eye(3, k=-1), rng.standard_normal((3, 2)), rng.standard_normal((2, 3)),
                      np.zeros((2, 2)))


SYSTEMS = [random_stable(*size) for size in SIZES] + [fir()]
IDS = [f"n{n}m{m}p{p}{'D' if d else ''}" for n, m, p, d, _ in SIZES] + ["fir-n3m2p2"]


def spectral_mean_anisotropy(filt: StateSpace) -> float:
    """-(1/4 pi) int ln det(m S / ((1/2 pi) int tr S)) dw by the periodic trapezoid rule,
    doubling the number of points until two estimates agree to 1e-10."""
    m, previous = filt.p, math.inf
    for exponent in range(10, 22):
        theta = 2.0 * np.pi * np.arange(2 ** exponent) / 2 ** exponent
        G = frequency_response(filt, theta)
        S = G @ np.conj(np.transpose(G, (0, 2, 1)))
        power = float(np.mean(np.trace(S, axis1=1, axis2=2).real))
        value = -0.5 * float(np.mean(np.linalg.slogdet(m * S / power)[1]))
        if abs(value - previous) <= 1e-10 * max(1.0, abs(value)):
            return value
        previous = value
    raise AssertionError("spectral quadrature did not converge")


def power_gain(F: StateSpace, G: StateSpace) -> float:
    """||F G||_2 / ||G||_2: output power over input power for white noise through G."""
    return h2_norm(F.series(G)) / h2_norm(G)


@pytest.mark.parametrize("sys", SYSTEMS, ids=IDS)
def test_hinf_two_methods_and_grid_agree(sys: StateSpace) -> None:
    value, theta = hinf_norm(sys)
    riccati = hinf_norm_riccati(sys)
    assert riccati == pytest.approx(value, rel=1e-7)
    grid = np.linspace(0.0, np.pi, 4001)
    sampled = max(np.linalg.norm(M, 2) for M in frequency_response(sys, grid))
    assert sampled <= value * (1 + 1e-12)
    assert sampled >= value * (1 - 1e-3)
    assert np.linalg.norm(frequency_response(sys, theta)[0], 2) == pytest.approx(value, rel=1e-12)


def test_h2_norm_matches_impulse_response_energy() -> None:
    sys = SYSTEMS[1]
    energy = np.sum(sys.D ** 2)
    Ak_B = sys.B.copy()
    for _ in range(2000):
        energy += np.sum((sys.C @ Ak_B) ** 2)
        Ak_B = sys.A @ Ak_B
    assert h2_norm(sys) == pytest.approx(math.sqrt(energy), rel=1e-10)


@pytest.mark.parametrize("sys", SYSTEMS, ids=IDS)
def test_level_zero_is_scaled_h2_norm(sys: StateSpace) -> None:
    assert anisotropic_norm(sys, 0.0).value == pytest.approx(h2_norm(sys) / math.sqrt(sys.m),
                                                             rel=1e-14)
    # and the limit from above is continuous
    assert anisotropic_norm(sys, 1e-8).value == pytest.approx(h2_norm(sys) / math.sqrt(sys.m),
                                                              rel=1e-3)


@pytest.mark.parametrize("sys", SYSTEMS, ids=IDS)
def test_norm_nondecreasing_and_approaches_hinf_from_below(sys: StateSpace) -> None:
    hinf = hinf_norm(sys)[0]
    levels = [0.0, 1e-3, 0.01, 0.1, 0.25, 0.5, 1.0, 2.0, 5.0, 10.0, 30.0]
    results = [anisotropic_norm(sys, a) for a in levels]
    resolved = [r.value for r in results if r.resolved]
    assert len(resolved) >= 8
    assert all(b >= a * (1 - 1e-12) for a, b in zip(resolved, resolved[1:]))
    for r in results:
        low, high = r.interval
        assert low <= high <= hinf * (1 + 1e-12)
        assert low >= resolved[-1] * (1 - 1e-12) or r.resolved
        assert high - low <= 1e-9 * low or not r.resolved
    gaps = [hinf - r.value for r in results]
    assert gaps[-1] <= 1e-3 * hinf
    assert gaps[-1] < gaps[5] < gaps[0]


@pytest.mark.parametrize("sys", SYSTEMS, ids=IDS)
@pytest.mark.parametrize("a", [0.05, 0.5, 2.0])
def test_worst_case_filter_attains_norm_at_its_level(sys: StateSpace, a: float) -> None:
    G = worst_case_filter(sys, a)
    norm = anisotropic_norm(sys, a)
    assert norm.resolved
    assert power_gain(sys, G) == pytest.approx(norm.value, rel=1e-8)
    assert mean_anisotropy(G) == pytest.approx(a, rel=1e-8)
    assert spectral_mean_anisotropy(G) == pytest.approx(a, rel=1e-6)


@pytest.mark.parametrize("sys", SYSTEMS, ids=IDS)
def test_random_shaping_filters_never_beat_the_norm(sys: StateSpace) -> None:
    rng = np.random.default_rng(100 + sys.n)
    m = sys.m
    for _trial in range(12):
        k = int(rng.integers(1, 4))
        filt = StateSpace(
            rng.standard_normal((k, k)) * 0.25 + np.diag(rng.uniform(-0.9, 0.9, k)) * 0.7,
            rng.standard_normal((k, m)), rng.standard_normal((m, k)),
            np.eye(m) + 0.3 * rng.standard_normal((m, m)))
        if filt.spectral_radius >= 0.98:
            continue
        level = mean_anisotropy(filt)
        assert level == pytest.approx(spectral_mean_anisotropy(filt), rel=1e-6, abs=1e-10)
        assert power_gain(sys, filt) <= anisotropic_norm(sys, level).value * (1 + 1e-9)


def test_siso_coloured_norm_differs_from_h2_but_all_pass_equals() -> None:
    sys = SYSTEMS[3]  # SISO, not all-pass
    assert sys.m == 1
    h2 = h2_norm(sys)
    assert anisotropic_norm(sys, 1.0).value > 1.05 * h2
    pole = 0.6  # (1 - p z)/(z - p) = -p + (1 - p^2)/(z - p): |F| = 1 on the circle
    allpass = StateSpace(np.array([[pole]]), np.array([[1.0]]), np.array([[1 - pole ** 2]]),
                         np.array([[-pole]]))
    assert h2_norm(allpass) == pytest.approx(1.0, rel=1e-12)
    assert hinf_norm(allpass)[0] == pytest.approx(1.0, rel=1e-10)
    for a in (0.1, 1.0, 5.0):
        assert anisotropic_norm(allpass, a).value == pytest.approx(1.0, rel=1e-10)


def test_unresolvable_level_is_reported_as_interval() -> None:
    sys = SYSTEMS[1]
    hinf = hinf_norm(sys)[0]
    result = anisotropic_norm(sys, 500.0)
    assert not result.resolved
    low, high = result.interval
    assert high == pytest.approx(hinf, rel=1e-14)
    assert 1e-9 * low < high - low < 1e-4 * low
    assert low >= anisotropic_norm(sys, 5.0).value
    with pytest.raises(ValueError, match="a: 500"):
        worst_case_filter(sys, 500.0)
    # when the bracket is narrower than 1e-9 the level counts as resolved: here |F| varies by
    # 2e-5 over the circle (1 + 1e-5 / (z - 0.5)), so N(q) is within 1e-9 of ||F||_inf long
    # before double precision gives out. (SYSTEMS[2] used to be this case only because its
    # H-infinity norm was 4e-12 low: the level solver then accepted Riccati solutions past the
    # true end of the q interval, issue 15.)
    flat = StateSpace(np.array([[0.5]]), np.ones((1, 1)), np.array([[1e-5]]), np.ones((1, 1)))
    narrow = anisotropic_norm(flat, 500.0)
    assert narrow.resolved and narrow.upper - narrow.value <= 1e-9 * narrow.value
    assert narrow.upper == pytest.approx(1.0 + 2e-5, rel=1e-14)   # |F(1)| = 1 + 1e-5 / 0.5


def test_unstable_system_is_rejected() -> None:
    unstable = StateSpace(np.array([[1.01]]), np.ones((1, 1)), np.ones((1, 1)), np.zeros((1, 1)))
    for fn in (h2_norm, hinf_norm, hinf_norm_riccati, lambda s: anisotropic_norm(s, 0.1),
               mean_anisotropy):
        with pytest.raises(ValueError, match="Schur-stable.*1.01"):
            fn(unstable)


@pytest.mark.parametrize("a", [-0.1, math.nan, math.inf])
def test_bad_level_is_rejected(a: float) -> None:
    with pytest.raises(ValueError, match="a: mean anisotropy level must be finite and >= 0"):
        anisotropic_norm(SYSTEMS[0], a)


def test_bad_matrices_are_rejected() -> None:
    with pytest.raises(ValueError, match="B: must have 2 rows"):
        StateSpace(np.eye(2), np.ones((3, 1)), np.ones((1, 2)), np.zeros((1, 1)))
    with pytest.raises(ValueError, match="D: shape must be"):
        StateSpace(np.eye(2) * 0.5, np.ones((2, 1)), np.ones((1, 2)), np.zeros((2, 2)))
    with pytest.raises(ValueError, match="A: entries must be finite"):
        StateSpace(np.array([[np.nan]]), np.ones((1, 1)), np.ones((1, 1)), np.zeros((1, 1)))


def test_mean_anisotropy_of_white_delayed_and_degenerate_signals() -> None:
    one = np.ones((1, 1))
    static = StateSpace(np.zeros((0, 0)), np.zeros((0, 2)), np.zeros((2, 0)), np.diag([1.0, 3.0]))
    # unequal variances: -1/2 ln det(2 diag(1, 9) / 10)
    assert mean_anisotropy(static) == pytest.approx(-0.5 * math.log(4 * 9 / 100), rel=1e-12)
    assert mean_anisotropy(StateSpace(np.zeros((1, 1)), one, one, 0 * one)) == 0.0  # z^-1 w
    pole = 0.5  # AR(1): innovations variance 1, power 1 / (1 - p^2)
    assert mean_anisotropy(StateSpace(pole * one, one, one, 0 * one)) == pytest.approx(
        -0.5 * math.log(1 - pole ** 2), rel=1e-12)
    rank_one = StateSpace(pole * one, one, np.ones((2, 1)), np.zeros((2, 1)))
    assert mean_anisotropy(rank_one) == math.inf


def test_all_pass_has_no_unique_worst_case_filter() -> None:
    allpass = StateSpace(np.array([[0.6]]), np.ones((1, 1)), np.array([[0.64]]),
                         np.array([[-0.6]]))
    with pytest.raises(ValueError, match="constant on the unit circle"):
        worst_case_filter(allpass, 1.0)


@pytest.mark.parametrize("a", [0.25, 2.0, 10.0, 20.0])
def test_ill_conditioned_paper_closed_loop(a: float) -> None:
    """The LQR closed loop of the paper plant (cond(A) ~ 1e5): the level equation still
    resolves up to a = 20 and the worst-case filter reproduces norm and level."""
    import scipy.linalg as sla

    from synthesis.plant import paper_plant
    plant = paper_plant()
    Q, R = plant.C_zx.T @ plant.C_zx, plant.D_zu.T @ plant.D_zu
    X = sla.solve_discrete_are(plant.A, plant.B, Q, R)
    K = -np.linalg.solve(R + plant.B.T @ X @ plant.B, plant.B.T @ X @ plant.A)
    cl = StateSpace(plant.A + plant.B @ K, plant.B_xw, plant.C_zx + plant.D_zu @ K,
                    np.zeros((7, 6)))
    norm = anisotropic_norm(cl, a)
    assert norm.resolved and norm.value < norm.hinf
    G = worst_case_filter(cl, a)
    assert power_gain(cl, G) == pytest.approx(norm.value, rel=1e-9)
    assert mean_anisotropy(G) == pytest.approx(a, rel=1e-7)
