"""Fast simulation of discrete LTI systems and seeded sampling of shaping filters.

The recursion ``x+ = A x + B u, y = C x + D u`` runs in the complex Schur basis of A
(``A = U T U^H``, U unitary, T upper triangular): coordinate i obeys the scalar recursion
``xi_i+ = T_ii xi_i + (U^H B u)_i + sum_{j > i} T_ij xi_j``, solved last coordinate first, each
by one first-order ``scipy.signal.lfilter`` call (a loop in C). A unitary change of basis is
backward stable, unlike a diagonalisation of a non-normal A. Cost: n lfilter calls plus
O(N n^2) vector work; 2e5 samples of a 12-state, 6-channel filter take about 0.13 s of
CPU (``benchmarks/attenuation.py``).
"""

from __future__ import annotations

import numpy as np
import scipy.linalg as sla
from scipy.signal import lfilter

from moving_slide.errors import BadInput
from synthesis.sysnorm import StateSpace

__all__ = ["simulate", "stationary_covariance", "stationary_state", "sample"]


def _check_count(name: str, value: int) -> int:
    if isinstance(value, bool) or not isinstance(value, (int, np.integer)) or value < 1:
        raise BadInput(f"{name}: must be an integer >= 1, got {value!r}")
    return int(value)


def simulate(sys: StateSpace, inputs: np.ndarray, x0: np.ndarray | None = None) -> np.ndarray:
    """Outputs ``y_k = C x_k + D u_k`` for ``k = 0..N-1``, ``x_{k+1} = A x_k + B u_k``.

    Parameters
    ----------
    sys : StateSpace
        Any discrete system (stability is not required, but an unstable one grows).
    inputs : ndarray, shape (N, m)
        The input sequence, one row per sample.
    x0 : ndarray, shape (n,), optional
        Initial state, zero by default.

    Returns
    -------
    ndarray, shape (N, p)

    Examples
    --------
    >>> one = np.ones((1, 1))
    >>> ar1 = StateSpace(0.5 * one, one, 0.5 * one, one)   # y_k = 0.5 y_{k-1} + u_k
    >>> simulate(ar1, np.array([[1.0], [0.0], [0.0]])).ravel().tolist()
    [1.0, 0.5, 0.25]
    """
    u = np.asarray(inputs, dtype=float)
    if u.ndim != 2 or u.shape[1] != sys.m:
        raise BadInput(f"inputs: shape must be (N, {sys.m}), got {u.shape}")
    if not np.all(np.isfinite(u)):
        raise BadInput("inputs: entries must be finite (no NaN or inf)")
    n, N = sys.n, u.shape[0]
    x0 = np.zeros(n) if x0 is None else np.asarray(x0, dtype=float)
    if x0.shape != (n,):
        raise BadInput(f"x0: shape must be ({n},), got {x0.shape}")
    y = u @ sys.D.T
    if n == 0 or N == 0:
        return y
    T, U = sla.schur(sys.A, output="complex")
    M = U.conj().T @ sys.B
    drive = (M.real @ u.T) + 1j * (M.imag @ u.T)  # (n, N): input of each Schur coordinate
    xi0 = U.conj().T @ x0
    xi = np.empty((n, N), dtype=complex)
    for i in range(n - 1, -1, -1):
        forcing = drive[i]
        if i + 1 < n:  # whole rows of xi: contiguous, no copy (the last column is unused)
            forcing = forcing + T[i, i + 1:] @ xi[i + 1:]
        forcing = forcing[:-1]
        lam = T[i, i]
        xi[i, 0] = xi0[i]
        if N > 1:
            # lfilter: v_k = forcing_k + lam v_{k-1}, v_{-1} = xi_0, so v_k = xi_{k+1}
            xi[i, 1:] = lfilter([1.0], [1.0, -lam], forcing, zi=[lam * xi0[i]])[0]
    CU = sys.C @ U
    return y + (CU.real @ xi.real - CU.imag @ xi.imag).T


def stationary_covariance(sys: StateSpace) -> np.ndarray:
    """P = A P A' + B B': the state covariance of a stable system driven by unit white noise.

    Examples
    --------
    >>> one = np.ones((1, 1))
    >>> float(stationary_covariance(StateSpace(0.5 * one, one, one, one))[0, 0])
    1.3333333333333333
    """
    sys.require_stable()
    P = sla.solve_discrete_lyapunov(sys.A, sys.B @ sys.B.T)
    return 0.5 * (P + P.T)


def stationary_state(sys: StateSpace, rng: np.random.Generator) -> np.ndarray:
    """A state drawn from the stationary distribution N(0, P) (:func:`stationary_covariance`)
    of a stable system driven by unit white noise.

    Examples
    --------
    >>> one = np.ones((1, 1))
    >>> stationary_state(StateSpace(0.5 * one, one, one, one), np.random.default_rng(0)).shape
    (1,)
    """
    values, vectors = np.linalg.eigh(stationary_covariance(sys))
    return (vectors * np.sqrt(np.clip(values, 0.0, None))) @ rng.standard_normal(sys.n)


def sample(filt: StateSpace, n_samples: int, rng: np.random.Generator) -> np.ndarray:
    """N samples of a stable filter's output driven by unit white Gaussian noise, stationary.

    The initial state is drawn from the stationary distribution (:func:`stationary_state`),
    so the sequence has no start-up transient: every sample has the stationary covariance.
    ``rng`` draws the initial state first, then the noise.

    Parameters
    ----------
    filt : StateSpace
        A Schur-stable filter (m inputs, p outputs).
    n_samples : int
        N >= 1.
    rng : numpy.random.Generator
        Source of all randomness: the same seed gives the same samples.

    Returns
    -------
    ndarray, shape (N, p)

    Examples
    --------
    >>> from synthesis.shaping import anisotropic_filter
    >>> f = anisotropic_filter(0.3, 6, rng=np.random.default_rng(0))
    >>> w = sample(f.filter, 200_000, np.random.default_rng(1))
    >>> w.shape, round(float(np.mean(w ** 2)), 1)   # unit power per channel on average
    ((200000, 6), 1.0)
    """
    n_samples = _check_count("n_samples", n_samples)
    x0 = stationary_state(filt, rng)
    return simulate(filt, rng.standard_normal((n_samples, filt.m)), x0)
