"""The Schur-basis simulation against the plain recursion and scipy; stationary sampling."""

from __future__ import annotations

import numpy as np
import pytest
from scipy.signal import dlsim

from synthesis.sampling import sample, simulate, stationary_covariance, stationary_state
from synthesis.shaping import anisotropic_filter
from synthesis.sysnorm import StateSpace


def plain_recursion(sys: StateSpace, u: np.ndarray, x0: np.ndarray) -> np.ndarray:
    x, out = x0.copy(), []
    for row in u:
        out.append(sys.C @ x + sys.D @ row)
        x = sys.A @ x + sys.B @ row
    return np.array(out)


def non_normal(n: int, seed: int) -> StateSpace:
    """Stable, strongly non-normal A (a Jordan-like chain) with feedthrough."""
    rng = np.random.default_rng(seed)
    A = np.diag(rng.uniform(-0.9, 0.9, n)) + np.diag(np.full(n - 1, 3.0), 1)
    Q = np.linalg.qr(rng.standard_normal((n, n)))[0]
    return StateSpace(Q @ A @ Q.T, rng.standard_normal((n, 2)), rng.standard_normal((3, n)),
                      rng.standard_normal((3, 2)))


def rotation_pairs(seed: int) -> StateSpace:
    """Complex pole pairs and a repeated real pole (a defective block)."""
    rng = np.random.default_rng(seed)
    c, s = 0.95 * np.cos(0.3), 0.95 * np.sin(0.3)
    A = np.zeros((5, 5))
    A[:2, :2] = [[c, -s], [s, c]]
    A[2:4, 2:4] = [[0.5, 1.0], [0.0, 0.5]]
    A[4, 4] = -0.7
    A[0, 4] = 2.0
    return StateSpace(A, rng.standard_normal((5, 1)), rng.standard_normal((2, 5)),
                      np.zeros((2, 1)))


@pytest.mark.parametrize("sys", [non_normal(6, 1), non_normal(3, 2), rotation_pairs(3)],
                         ids=["nonnormal6", "nonnormal3", "rotations"])
def test_simulate_matches_plain_recursion_and_dlsim(sys: StateSpace) -> None:
    rng = np.random.default_rng(0)
    u = rng.standard_normal((3000, sys.m))
    x0 = rng.standard_normal(sys.n)
    y = simulate(sys, u, x0)
    scale = np.abs(y).max()
    assert np.abs(y - plain_recursion(sys, u, x0)).max() <= 1e-11 * scale
    _, y_scipy, _ = dlsim((sys.A, sys.B, sys.C, sys.D, 1.0), u, x0=x0)
    assert np.abs(y - y_scipy).max() <= 1e-11 * scale


def test_simulate_static_and_single_sample() -> None:
    static = StateSpace(np.zeros((0, 0)), np.zeros((0, 2)), np.zeros((1, 0)), [[2.0, -1.0]])
    u = np.array([[1.0, 1.0], [0.5, 3.0]])
    assert simulate(static, u).ravel().tolist() == [1.0, -2.0]
    sys = non_normal(3, 4)
    x0 = np.array([1.0, -2.0, 0.5])
    assert np.allclose(simulate(sys, u[:1], x0), plain_recursion(sys, u[:1], x0), rtol=1e-12)


def test_sample_is_stationary_from_the_first_sample() -> None:
    f = anisotropic_filter(1.0, 2, rng=np.random.default_rng(5)).filter
    expected = f.C @ stationary_covariance(f) @ f.C.T + f.D @ f.D.T
    firsts = np.array([sample(f, 1, np.random.default_rng(seed))[0] for seed in range(1500)])
    # 1500 independent first samples: each second moment within 4.5 of its standard errors
    products = firsts[:, :, None] * firsts[:, None, :]
    standard_error = products.std(axis=0) / np.sqrt(firsts.shape[0])
    assert np.all(np.abs(products.mean(axis=0) - expected) <= 4.5 * standard_error)
    long = sample(f, 200_000, np.random.default_rng(1))
    assert np.allclose(long.T @ long / long.shape[0], expected, atol=0.05)


def test_sample_is_seeded() -> None:
    f = anisotropic_filter(0.5, 3, rng=np.random.default_rng(0)).filter
    a = sample(f, 1000, np.random.default_rng(9))
    assert np.array_equal(a, sample(f, 1000, np.random.default_rng(9)))
    assert not np.allclose(a, sample(f, 1000, np.random.default_rng(10)))


def test_stationary_covariance_solves_its_lyapunov_equation() -> None:
    sys = non_normal(4, 7)
    P = stationary_covariance(sys)
    assert np.allclose(sys.A @ P @ sys.A.T + sys.B @ sys.B.T, P, rtol=1e-10, atol=1e-12)
    assert stationary_state(sys, np.random.default_rng(0)).shape == (4,)


def test_bad_input_is_rejected() -> None:
    sys = non_normal(3, 1)
    with pytest.raises(ValueError, match=r"inputs: shape must be \(N, 2\)"):
        simulate(sys, np.zeros((5, 3)))
    with pytest.raises(ValueError, match="inputs: entries must be finite"):
        simulate(sys, np.full((5, 2), np.nan))
    with pytest.raises(ValueError, match=r"x0: shape must be \(3,\)"):
        simulate(sys, np.zeros((5, 2)), np.zeros(2))
    with pytest.raises(ValueError, match="n_samples: must be an integer >= 1, got 0"):
        sample(sys, 0, np.random.default_rng(0))
    unstable = StateSpace([[1.5]], [[1.0]], [[1.0]], [[0.0]])
    with pytest.raises(ValueError, match="Schur-stable"):
        sample(unstable, 10, np.random.default_rng(0))
