"""Norms of stable discrete-time LTI systems: H2, H-infinity, anisotropic (docs/theory.md).

Every function takes a :class:`StateSpace` ``F = (A, B, C, D)`` (x+ = A x + B w, z = C x + D w)
and raises ``ValueError`` if it is not Schur-stable.
"""

from __future__ import annotations

import math
from dataclasses import dataclass
from functools import cached_property

import numpy as np
import scipy.linalg as sla

from moving_slide.errors import BadInput

__all__ = [
    "StateSpace", "h2_norm", "hinf_norm", "hinf_norm_riccati", "riccati_disagrees",
    "AnisotropicNorm", "anisotropic_norm", "mean_anisotropy", "worst_case_filter",
    "frequency_response",
]


@dataclass(frozen=True)
class StateSpace:
    """x+ = A x + B w, z = C x + D w, sampling period dt (1.0 if unknown)."""

    A: np.ndarray
    B: np.ndarray
    C: np.ndarray
    D: np.ndarray
    dt: float = 1.0

    def __post_init__(self) -> None:
        mats = {}
        for name in ("A", "B", "C", "D"):
            value = np.array(getattr(self, name), dtype=float)
            if value.ndim != 2:
                raise BadInput(f"{name}: must be a 2-D matrix, got {value.ndim}-D")
            if not np.all(np.isfinite(value)):
                raise BadInput(f"{name}: entries must be finite (no NaN or inf)")
            value.setflags(write=False)
            mats[name] = value
        n = mats["A"].shape[0]
        if mats["A"].shape != (n, n):
            raise BadInput(f"A: must be square, got {mats['A'].shape}")
        if mats["B"].shape[0] != n:
            raise BadInput(f"B: must have {n} rows (n_x), got {mats['B'].shape}")
        if mats["C"].shape[1] != n:
            raise BadInput(f"C: must have {n} columns (n_x), got {mats['C'].shape}")
        if mats["D"].shape != (mats["C"].shape[0], mats["B"].shape[1]):
            raise BadInput(f"D: shape must be {(mats['C'].shape[0], mats['B'].shape[1])}, "
                             f"got {mats['D'].shape}")
        if not (np.isfinite(self.dt) and self.dt > 0):
            raise BadInput(f"dt: must be finite and > 0, got {self.dt}")
        for name, value in mats.items():
            object.__setattr__(self, name, value)

    @property
    def n(self) -> int:
        return self.A.shape[0]

    @property
    def m(self) -> int:
        """Number of inputs."""
        return self.B.shape[1]

    @property
    def p(self) -> int:
        """Number of outputs."""
        return self.C.shape[0]

    @cached_property
    def products(self) -> tuple[np.ndarray, np.ndarray | None, np.ndarray | None, np.ndarray]:
        """(C'C, D'D, D'C, BB') computed once; D'D and D'C are None when D = 0."""
        if np.any(self.D):
            return self.C.T @ self.C, self.D.T @ self.D, self.D.T @ self.C, self.B @ self.B.T
        return self.C.T @ self.C, None, None, self.B @ self.B.T

    @cached_property
    def poles(self) -> np.ndarray:
        """Eigenvalues of A (computed once)."""
        return np.linalg.eigvals(self.A)

    @property
    def spectral_radius(self) -> float:
        return float(np.abs(self.poles).max()) if self.n else 0.0

    def require_stable(self) -> None:
        """ValueError unless A is Schur-stable."""
        rho = self.spectral_radius
        if not rho < 1.0:
            raise BadInput(f"system: must be Schur-stable (spectral radius {rho:.6g} must "
                             f"be < 1)")

    def series(self, first: StateSpace) -> StateSpace:
        """The cascade self(first(.)): first's output drives self."""
        A = np.block([[first.A, np.zeros((first.n, self.n))], [self.B @ first.C, self.A]])
        B = np.vstack([first.B, self.B @ first.D])
        C = np.hstack([self.D @ first.C, self.C])
        return StateSpace(A, B, C, self.D @ first.D, self.dt)


def frequency_response(sys: StateSpace, theta: np.ndarray | float) -> np.ndarray:
    """F(e^{j theta}) for an array of angular frequencies theta [rad/sample]: (k, p, m)."""
    thetas = np.atleast_1d(np.asarray(theta, dtype=float))
    if sys.n == 0:
        return np.broadcast_to(sys.D.astype(complex), (thetas.size,) + sys.D.shape).copy()
    pencil = np.exp(1j * thetas)[:, None, None] * np.eye(sys.n) - sys.A
    rhs = np.broadcast_to(sys.B.astype(complex), (thetas.size,) + sys.B.shape)
    return sys.C @ np.linalg.solve(pencil, rhs) + sys.D


def _sigma_max(sys: StateSpace, theta: np.ndarray) -> np.ndarray:
    """Largest singular value of F(e^{j theta}) at each theta."""
    return np.linalg.svd(frequency_response(sys, theta), compute_uv=False)[:, 0]


def h2_norm(sys: StateSpace) -> float:
    """||F||_2 = sqrt(tr(C W C' + D D')), W = A W A' + B B' the controllability Gramian."""
    sys.require_stable()
    W = _stein(sys.A, sys.B @ sys.B.T) if sys.n else np.zeros((0, 0))
    if W is None:
        raise BadInput("h2_norm: the Gramian's Lyapunov equation did not converge")
    return math.sqrt(max(float(np.sum((sys.C @ W) * sys.C) + np.sum(sys.D ** 2)), 0.0))


def _symplectic_pencil(sys: StateSpace) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """(M0, M1, E): gamma is a singular value of F(e^{j theta}) iff z = e^{j theta} is an
    eigenvalue of the pencil (M0 + gamma^-2 M1, E).

    With F~(z) = F(1/z)' the adjoint, gamma^2 w = F~ F w reads, in v = (x, xi, w) (state,
    adjoint state, input):

        z [I 0 0; 0 -A' 0; 0 -B' 0] v = ([A 0 B; 0 -I 0; 0 0 -I]
                                          + [0 0 0; C'C 0 C'D; D'C 0 D'D] / gamma^2) v.

    Nothing is inverted: neither (gamma^2 I - D'D), singular at theta = pi as gamma -> ||D||
    in the Hamiltonian of the bilinear transform (which lost the crossings near Nyquist and
    missed those peaks, issue 15), nor A (finite impulse responses)."""
    n, m = sys.n, sys.m
    CtC, DtD, DtC, _ = sys.products
    N = 2 * n + m
    M0, M1, E = np.zeros((N, N)), np.zeros((N, N)), np.zeros((N, N))
    M0[:n, :n], M0[:n, 2 * n:] = sys.A, sys.B
    M0[n:, n:] = -np.eye(n + m)
    M1[n:2 * n, :n] = CtC
    if DtC is not None:
        M1[n:2 * n, 2 * n:], M1[2 * n:, :n], M1[2 * n:, 2 * n:] = DtC.T, DtC, DtD
    E[:n, :n] = np.eye(n)
    E[n:2 * n, n:2 * n], E[2 * n:, n:2 * n] = -sys.A.T, -sys.B.T
    return M0, M1, E


# Relative distance from the unit circle within which a pencil eigenvalue counts as a
# crossing. Two crossings delta apart (a peak barely above gamma) leave the circle by ~1e-16 /
# delta under rounding; an extra, wrong crossing only costs one more evaluation of sigma_max.
_CIRCLE_TOL = 1e-6
_ggev = sla.get_lapack_funcs("ggev", (np.zeros((1, 1)),))


def _unit_circle_crossings(pencil: tuple[np.ndarray, np.ndarray, np.ndarray],
                           gamma: float) -> np.ndarray:
    """theta in [0, pi] where gamma is a singular value of F(e^{j theta}), sorted: the
    unit-circle eigenvalues of the symplectic pencil (QZ, LAPACK ggev)."""
    M0, M1, E = pencil
    alphar, alphai, beta, *_, info = _ggev(M0 + M1 / gamma ** 2, E, compute_vl=0, compute_vr=0)
    if info != 0:
        raise ValueError(f"hinf_norm: QZ of the symplectic pencil failed (LAPACK info {info})")
    alpha = alphar + 1j * alphai
    # |alpha| = |beta| (1 +- tol): z = alpha / beta on the circle; beta = 0 (infinite) drops out
    on_circle = np.abs(np.abs(alpha) - np.abs(beta)) <= _CIRCLE_TOL * np.abs(beta)
    return np.sort(np.abs(np.angle(alpha[on_circle] * np.sign(beta[on_circle]))))


def hinf_norm(sys: StateSpace, rtol: float = 1e-12) -> tuple[float, float]:
    """(||F||_inf, theta_peak): Bruinsma-Steinbuch iteration on the symplectic pencil.

    The value is a singular value attained at theta_peak (a lower bound); the pencil at
    (1 + 2 rtol) times it has no crossing that encloses a higher value, so nothing exceeds it
    by more, down to what rounding resolves: two crossings closer than ~1e-10 rad (a peak of
    half-width w less than ~(1e-10 / w)^2 above that level) are not told apart. Each step
    evaluates sigma_max in the middle of every interval between consecutive crossings and of
    the end intervals [0, first] and [last, pi] (issue 15: a peak before the first or after
    the last crossing is never skipped, even if rounding loses a crossing near 0 or pi).

    Examples
    --------
    >>> import numpy as np
    >>> lowpass = StateSpace(np.array([[0.5]]), np.array([[1.0]]), np.array([[0.5]]),
    ...                      np.array([[0.0]]))
    >>> value, theta = hinf_norm(lowpass)   # 0.5 / |1 - 0.5| at theta = 0
    >>> round(value, 12), theta
    (1.0, 0.0)
    """
    sys.require_stable()
    if sys.m == 0 or sys.p == 0:
        return 0.0, 0.0
    # start from 0, pi and the angles of the poles, where lightly damped peaks sit; if F
    # vanishes there, n + 1 points in (0, pi) cannot all be zeros of F unless F = 0
    candidates = np.concatenate([[0.0, math.pi], np.abs(np.angle(sys.poles))])
    values = _sigma_max(sys, candidates)
    if values.max() == 0.0:
        candidates = np.linspace(0.0, math.pi, sys.n + 3)[1:-1]
        values = _sigma_max(sys, candidates)
        if values.max() == 0.0:
            return 0.0, 0.0
    best = int(np.argmax(values))
    lower, theta_peak = float(values[best]), float(candidates[best])
    pencil = _symplectic_pencil(sys)
    for _ in range(50):
        gamma = (1.0 + 2.0 * rtol) * lower
        crossings = _unit_circle_crossings(pencil, gamma)
        if crossings.size == 0:
            break
        edges = np.concatenate([[0.0], crossings, [math.pi]])
        thetas = 0.5 * (edges[:-1] + edges[1:])
        values = _sigma_max(sys, thetas)
        best = int(np.argmax(values))
        if values[best] <= gamma:  # crossings without a higher value between them: rounding
            break
        lower, theta_peak = float(values[best]), float(thetas[best])
    else:
        raise BadInput("hinf_norm: Bruinsma-Steinbuch iteration did not converge")
    return lower, theta_peak


def _bounded_real_holds(sys: StateSpace, gamma: float) -> bool:
    """gamma > ||F||_inf iff the bounded-real DARE
    X = A'XA + C'C + (A'XB + C'D)(gamma^2 I - D'D - B'XB)^{-1}(B'XA + D'C) has a stabilising
    solution with gamma^2 I - D'D - B'XB > 0 (discrete bounded real lemma). It is docs/theory.md's
    Riccati equation at q = gamma^-2 (R = q X): a solvability test checked by its residual,
    independent of the Hamiltonian crossings used by hinf_norm."""
    if np.linalg.norm(sys.D, 2) >= gamma:
        return False
    return _riccati_point(sys, gamma ** -2) is not None


def riccati_disagrees(sys: StateSpace, value: float, rtol: float) -> float | None:
    """None if the bounded-real Riccati test confirms ||F||_inf = value to rtol: it holds at
    value (1 + rtol) and fails at value (1 - rtol), the two ends of the band a Riccati
    bisection would have to end in. Otherwise the bisection's value (hinf_norm_riccati),
    which then differs from ``value``: the cross-check of a pencil value (issue 15)."""
    if _bounded_real_holds(sys, value * (1.0 + rtol)) and not _bounded_real_holds(
            sys, value * (1.0 - rtol)):
        return None
    return hinf_norm_riccati(sys)


def hinf_norm_riccati(sys: StateSpace, rtol: float = 1e-10) -> float:
    """||F||_inf by bisection on the bounded-real Riccati condition (independent check)."""
    sys.require_stable()
    lower = max(float(_sigma_max(sys, np.array([0.0, math.pi])).max()),
                float(np.linalg.norm(sys.D, 2)))
    upper = max(2.0 * lower, 1e-300)
    while not _bounded_real_holds(sys, upper):
        lower, upper = upper, 2.0 * upper
    while upper - lower > rtol * upper:
        mid = 0.5 * (lower + upper)
        if _bounded_real_holds(sys, mid):
            upper = mid
        else:
            lower = mid
    return 0.5 * (lower + upper)


@dataclass(frozen=True)
class AnisotropicNorm:
    """||F||_a lies in ``interval`` = [value, upper]. ``resolved``: A(q) = a was solved (or
    the bracket is narrower than 1e-9 relative) and ``value`` is the norm. Otherwise double
    precision cannot resolve q near 1 / ||F||_inf^2 for this a (docs/theory.md): ``value`` is a
    lower bound and ``upper`` is N at the nearest q with A(q) >= a, or ||F||_inf."""

    value: float
    a: float
    q: float
    hinf: float
    resolved: bool
    upper: float

    @property
    def interval(self) -> tuple[float, float]:
        return (self.value, self.upper)


@dataclass(frozen=True)
class _RiccatiPoint:
    """docs/theory.md quantities at one q: mean anisotropy A(q), norm N(q), L and Sigma."""

    anisotropy: float
    norm: float
    L: np.ndarray
    Sigma: np.ndarray


def _dare_eigen(A: np.ndarray, G: np.ndarray, H: np.ndarray) -> np.ndarray | None:
    """X = A' X (I + G X)^{-1} A + H from the stable eigenvectors [U1; U2] of the symplectic
    matrix, X = U2 U1^{-1}, then one Newton step; None if A is singular or the split fails.
    (Eigenvectors, not an ordered Schur basis: 3x faster here; the Newton step and the
    caller's residual check, with doubling as fallback, make up for their conditioning.)"""
    n = A.shape[0]
    try:
        AiT = np.linalg.inv(A).T
        Z = np.vstack([np.hstack([A + G @ AiT @ H, -G @ AiT]), np.hstack([-AiT @ H, AiT])])
        if not np.all(np.isfinite(Z)):
            return None
        lam, V = np.linalg.eig(Z)
        stable = np.abs(lam) < 1.0
        if np.count_nonzero(stable) != n:
            return None
        U = V[:, stable]
        X = np.linalg.solve(U[:n].T, U[n:].T).T.real
        X = 0.5 * (X + X.T)
        # Newton step: with A_c = (I + G X)^{-1} A the correction solves
        # D = A_c' D A_c + f(X), f(X) the Riccati residual
        A_c = np.linalg.solve(np.eye(n) + G @ X, A)
        residual = A.T @ X @ A_c + H - X
        step = _stein(A_c.T, 0.5 * (residual + residual.T))
    except np.linalg.LinAlgError:  # singular A, U1 or I + G X
        return None
    return None if step is None else X + step


def _dare_doubling(A: np.ndarray, G: np.ndarray, H: np.ndarray,
                   max_iter: int = 60) -> np.ndarray | None:
    """X = A' X (I + G X)^{-1} A + H by structure-preserving doubling; None if it fails."""
    n = A.shape[0]
    eye = np.eye(n)
    for _ in range(max_iter):
        W = eye + G @ H
        try:
            Y = np.linalg.solve(W, np.hstack([A, G]))
        except np.linalg.LinAlgError:
            return None
        WA, WG = Y[:, :n], Y[:, n:]
        H_new = H + A.T @ H @ WA
        G = G + A @ WG @ A.T
        A = A @ WA
        change = np.abs(H_new - H).max()
        H = H_new
        if not change < math.inf:  # NaN or overflow
            return None
        if change <= 1e-15 * max(1.0, np.abs(H).max()):
            return 0.5 * (H + H.T)
    return None


def _stein(A: np.ndarray, Q: np.ndarray) -> np.ndarray | None:
    """P = A P A' + Q for Schur-stable A (None otherwise): by the eigenvectors of A, checked
    by its residual, else by squared Smith doubling."""
    lam, V = np.linalg.eig(A)
    if np.abs(lam).max() >= 1.0:
        return None
    try:
        Vi = np.linalg.inv(V)
        P = (V @ ((Vi @ Q @ Vi.conj().T) / (1.0 - np.outer(lam, lam.conj()))) @ V.conj().T).real
        if np.abs(A @ P @ A.T + Q - P).max() <= 1e-13 * np.abs(P).max():
            return 0.5 * (P + P.T)
    except np.linalg.LinAlgError:
        pass
    P, step_A = Q, A
    for _ in range(60):
        step = step_A @ P @ step_A.T
        P = P + step
        if np.abs(step).max() <= 1e-16 * np.abs(P).max():
            return P
        step_A = step_A @ step_A
    return None


def _riccati_point(sys: StateSpace, q: float) -> _RiccatiPoint | None:
    """The anisotropic-norm Riccati equation of docs/theory.md at q; None if q is out of reach.

    R = A'RA + q C'C + L' Sigma^{-1} L, L = Sigma (B'RA + q D'C),
    Sigma = (I - B'RB - q D'D)^{-1}, P = (A + BL) P (A + BL)' + B Sigma B'.
    R comes from the symplectic eigenvectors if its residual is at rounding level, else from
    doubling; a residual above 1e-10 (relative) means no stabilising solution at this q.
    """
    A, B, m = sys.A, sys.B, sys.m
    CtC, DtD, DtC, BBt = sys.products
    eye_m = np.eye(m)
    if DtD is None:  # D = 0, the closed loops of eq. (7)
        A_t, H, G = A, q * CtC, -BBt
    else:
        try:
            Rd_inv = np.linalg.inv(eye_m - q * DtD)  # must stay > 0 (q < ||D||^-2)
        except np.linalg.LinAlgError:
            return None
        # remove the cross term: A_t = A + B Rd^{-1} q D'C, H = q C'C + q^2 C'D Rd^{-1} D'C
        A_t = A + B @ Rd_inv @ (q * DtC)
        H = q * CtC + q * q * DtC.T @ Rd_inv @ DtC
        H = 0.5 * (H + H.T)
        G = -B @ Rd_inv @ B.T
    scale = max(float(np.abs(H).max()), 1e-300)
    for solve, tolerance in ((_dare_eigen, 1e-12), (_dare_doubling, 1e-10)):
        R = solve(A_t, G, H)
        if R is None:
            continue
        BtR = B.T @ R
        M = BtR @ B if DtD is None else BtR @ B + q * DtD  # I - Sigma^{-1}
        mu, W = np.linalg.eigh(0.5 * (M + M.T))
        if mu.max() >= 1.0:
            continue
        Sigma = (W / (1.0 - mu)) @ W.T
        N = BtR @ A if DtC is None else BtR @ A + q * DtC
        L = Sigma @ N
        residual = A.T @ (R @ A) + q * CtC + N.T @ L - R   # L' Sigma^{-1} L = N' L
        if np.abs(residual).max() <= tolerance * max(float(np.abs(R).max()), scale):
            break
    else:
        return None
    # P: None if A + BL is not Schur (not the stabilising solution: q past ||F||_inf^-2)
    P = _stein(A + B @ L, B @ Sigma @ B.T)
    if P is None:
        return None
    # tr(L P L' + Sigma) - m, computed without cancellation (docs/theory.md)
    excess = float(np.sum((L @ P) * L) + np.sum(Sigma * M))
    trace = m + excess
    # A(q) = 1/2 [m ln(tr/m) + ln det(I - M)], both terms by log1p
    anisotropy = 0.5 * (m * math.log1p(excess / m) + float(np.sum(np.log1p(-mu))))
    norm = math.sqrt(max(excess / trace / q, 0.0)) if q > 0 else 0.0
    return _RiccatiPoint(max(anisotropy, 0.0), norm, L, Sigma)


def _check_level(a: float) -> float:
    a = float(a)
    if not (math.isfinite(a) and a >= 0.0):
        raise BadInput(f"a: mean anisotropy level must be finite and >= 0, got {a}")
    return a


@dataclass(frozen=True)
class _Level:
    """Solution of A(q) = a: q, its Riccati point (the best lower-bound point if not
    resolved), and an upper bound on ||F||_a (N at a q with A(q) >= a, else ||F||_inf)."""

    q: float
    point: _RiccatiPoint
    resolved: bool
    upper: float


def _solve_level(sys: StateSpace, a: float, hinf: float) -> _Level:
    """q* with A(q*) = a (docs/theory.md).

    Solved in u = ln s, s = -ln(1 - q ||F||_inf^2), where ln A is smooth with slope going
    from 2 (A ~ q^2 near 0) to 1 (A ~ s near the end): secant steps (first slope 2) kept in the
    bracket [lo, hi] (bisection when they would leave it). Since A and N both increase with
    q, N(lo) <= ||F||_a <= N(hi). When double precision cannot resolve q any more (q repeats,
    or the Riccati equation has no stabilising solution closer to the end) the result is the
    bracket, resolved only if it is narrower than 1e-9 relative.
    """
    u_max = math.log(40.0)  # e^{-40} ~ 4e-18: q no longer differs from ||F||_inf^-2

    def q_of(u: float) -> float:
        return -math.expm1(-math.exp(u)) / hinf ** 2

    lo: tuple[float, float, _RiccatiPoint] | None = None  # (u, g, point) with g < 0
    hi: tuple[float, float, _RiccatiPoint] | None = None  # g >= 0
    best: _RiccatiPoint | None = None  # largest N(q) seen with A(q) < a: a lower bound
    seen: dict[float, tuple[_RiccatiPoint, float] | None] = {}  # q -> (point, g) or failed
    bad = math.inf          # smallest u known to be past the computable end
    u, prev = 0.0, None     # prev: the last evaluated (u, g)

    def bracket() -> _Level:
        if best is None:
            raise BadInput("anisotropic_norm: the Riccati equation has no stabilising "
                             "solution for any computable q")
        upper = min(hi[2].norm, hinf) if hi is not None else hinf
        resolved = upper - best.norm <= 1e-9 * best.norm
        return _Level(q_of(lo[0]), best, resolved, upper)  # type: ignore[index]

    for _ in range(100):
        q = q_of(u)
        entry = seen.get(q, False)
        if entry:  # q no longer moves with u: double precision resolution reached
            point, g = entry  # type: ignore[misc]
            return _Level(q, point, True, point.norm) if abs(g) < 1e-7 else bracket()
        point = _riccati_point(sys, q) if entry is False and u < bad else None
        if point is None:
            seen[q] = None
            bad = min(bad, u)
            if lo is not None and bad - lo[0] < 1e-6:  # N is flat this close to the end
                return bracket()
            u = 0.5 * ((lo[0] if lo else bad - 4.0) + bad)
            continue
        g = math.log(max(point.anisotropy, 1e-300)) - math.log(a)  # 0 only by underflow
        seen[q] = (point, g)
        if abs(g) < 1e-9:  # A(q) = a to 1e-9 relative: N is then exact to ~1e-10
            return _Level(q, point, True, point.norm)
        if g < 0.0:
            lo = (u, g, point) if lo is None or u > lo[0] else lo
            best = point if best is None or point.norm > best.norm else best
        else:
            hi = (u, g, point) if hi is None or u < hi[0] else hi
        slope = 2.0 if prev is None or prev[0] == u else (g - prev[1]) / (u - prev[0])
        step = -g / slope if slope > 0.1 else -g / 2.0
        prev = (u, g)
        candidate = u + step
        left = lo[0] if lo is not None else -math.inf
        right = min(hi[0] if hi is not None else math.inf, bad, u_max)
        if not left < candidate < right:
            candidate = 0.5 * (left + right) if math.isfinite(left) else right - 2.0
        u = candidate
    raise BadInput("anisotropic_norm: the level equation A(q) = a did not converge")


def anisotropic_norm(sys: StateSpace, a: float, hinf: float | None = None) -> AnisotropicNorm:
    """||F||_a by the Riccati method (docs/theory.md). ``hinf`` may pass a known ||F||_inf."""
    a = _check_level(a)
    sys.require_stable()
    if hinf is None:
        hinf = hinf_norm(sys)[0]
    m = sys.m
    h2_scaled = h2_norm(sys) / math.sqrt(m)
    if a == 0.0 or hinf == 0.0 or h2_scaled >= hinf * (1.0 - 1e-12):
        # a = 0, or F*F constant on the circle (e.g. all-pass): ||F||_a = ||F||_2 / sqrt(m)
        return AnisotropicNorm(h2_scaled, a, 0.0, hinf, True, h2_scaled)
    level = _solve_level(sys, a, hinf)
    value = min(level.point.norm, hinf)
    return AnisotropicNorm(value, a, level.q, hinf, level.resolved, max(level.upper, value))


def worst_case_filter(sys: StateSpace, a: float) -> StateSpace:
    """The shaping filter G = (A + BL, B Sigma^{1/2}, L, Sigma^{1/2}) of the worst-case input
    at level a (docs/theory.md): white noise through G has mean anisotropy a and attains ||F||_a."""
    a = _check_level(a)
    sys.require_stable()
    hinf = hinf_norm(sys)[0]
    if h2_norm(sys) / math.sqrt(sys.m) >= hinf * (1.0 - 1e-12):
        raise BadInput("system: F*F is constant on the unit circle, every input attains the "
                         "norm; there is no unique worst-case filter")
    if a == 0.0:
        return StateSpace(np.zeros((0, 0)), np.zeros((0, sys.m)), np.zeros((sys.m, 0)),
                          np.eye(sys.m), sys.dt)
    level = _solve_level(sys, a, hinf)
    if not level.resolved:
        raise BadInput(f"a: {a} is beyond the mean anisotropy double precision resolves for "
                         f"this system; use a smaller level")
    point = level.point
    root = sla.sqrtm(point.Sigma).real
    return StateSpace(sys.A + sys.B @ point.L, sys.B @ root, point.L, root, sys.dt)


def mean_anisotropy(filt: StateSpace) -> float:
    """Mean anisotropy of the output of the stable shaping filter G driven by white noise:
    A = -1/2 ln det(m Sigma_e / ||G||_2^2), Sigma_e the innovations covariance (docs/theory.md)."""
    filt.require_stable()
    m = filt.p
    total = h2_norm(filt) ** 2
    if total == 0.0:
        raise BadInput("filter: output is identically zero; mean anisotropy undefined")
    if filt.m < m:  # S(w) has rank <= m_in < m everywhere: not absolutely continuous
        return math.inf
    DD = filt.D @ filt.D.T
    if filt.n == 0:
        Sigma_e = DD
    else:
        try:
            # filtering Riccati: P = A P A' + BB' - (APC' + BD')(CPC' + DD')^{-1}(.)'
            P = sla.solve_discrete_are(filt.A.T, filt.C.T, filt.B @ filt.B.T, DD,
                                       s=filt.B @ filt.D.T)
        except (np.linalg.LinAlgError, ValueError) as error:
            raise BadInput(f"filter: the innovations Riccati equation has no stabilising "
                             f"solution (spectral density singular on the unit circle?): "
                             f"{error}") from None
        Sigma_e = filt.C @ P @ filt.C.T + DD
    sign, logdet = np.linalg.slogdet(m * Sigma_e / total)
    if sign <= 0:  # output confined to a subspace: not absolutely continuous
        return math.inf
    return -0.5 * float(logdet) + 0.0  # + 0.0: no -0.0 for white noise
