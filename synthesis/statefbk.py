"""State-feedback H2, H-infinity and anisotropic designs as convex problems (cvxpy + Clarabel).

Every design works on the *regulation* plant x+ = A x + B_xw w + B u, z = C_zx x + D_zu u
(ERRATA 6: the tracking formulation of eq. 8 has no strictly feasible point and K_r does not
enter T_zw); the reference gain is then Kr = F - Kx E (unit DC gain, ``GeneralisedPlant``).
The problem is solved in scaled coordinates (ERRATA 7): x = Tx x^, u = Tu u^, z^ = c z, with
Tx Tx' the LQR closed-loop state covariance and Tu Tu' its input covariance, so that the LQR
solution has unit state and input covariance and unit H2 norm. Every returned gain is checked
by the independent analysis of :mod:`synthesis.sysnorm`; disagreement raises SynthesisError.
"""

from __future__ import annotations

import math
import time
import warnings
from dataclasses import dataclass, field, replace
from functools import lru_cache

import cvxpy as cp
import numpy as np
import scipy.linalg as sla

from synthesis.plant import GeneralisedPlant
from synthesis.sysnorm import StateSpace, anisotropic_norm, h2_norm, hinf_norm

__all__ = ["SynthesisError", "SynthesisResult", "h2_design", "hinf_design",
           "anisotropic_design", "closed_loop", "design"]

# Relative agreement required between gamma and the closed loop's independently computed norm.
TOLERANCE = {"h2": 1e-4, "hinf": 1e-4, "anisotropic": 1e-5}
# Clarabel settings: its defaults first; if the status is inaccurate or the gain fails the
# check, tighter gaps with more regularisation, then tighter still.
_PASSES = (
    {},
    {"tol_gap_abs": 1e-10, "tol_gap_rel": 1e-10, "tol_feas": 1e-10,
     "static_regularization_constant": 1e-7, "max_iter": 100},
    {"tol_gap_abs": 1e-12, "tol_gap_rel": 1e-12, "tol_feas": 1e-12, "tol_ktratio": 1e-10,
     "max_iter": 200},
)


class SynthesisError(ValueError):
    """The convex problem was not solved to optimality or its gain failed verification."""


@dataclass(frozen=True)
class SynthesisResult:
    """A designed state feedback u = Kx x + Kr r (eq. 5) and how it was obtained.

    ``a`` is the design level (anisotropic) or the level at which ``norms["anisotropic"]`` of
    an H2 / H-infinity closed loop is reported. ``gamma`` is the optimum of the convex problem
    (unscaled); ``norms`` are the regulation closed loop's h2, hinf and anisotropic (at ``a``)
    norms by :mod:`synthesis.sysnorm`. ``solve_s`` is Clarabel's time, ``wall_s`` includes
    building (or fetching the cached) problem, scaling and verification.
    """

    method: str
    a: float
    Kx: np.ndarray
    Kr: np.ndarray
    gamma: float
    status: str
    iterations: int
    solve_s: float
    wall_s: float
    norms: dict[str, float] = field(default_factory=dict)

    def as_dict(self) -> dict[str, object]:
        """JSON-ready summary (the CLI's --json)."""
        return {"method": self.method, "a": self.a, "gamma": self.gamma, "status": self.status,
                "iterations": self.iterations, "solve_s": self.solve_s, "wall_s": self.wall_s,
                "Kx": self.Kx.tolist(), "Kr": self.Kr.tolist(), "norms": dict(self.norms)}


def closed_loop(plant: GeneralisedPlant, Kx: np.ndarray) -> StateSpace:
    """T_zw of u = Kx x on the regulation plant: (A + B Kx, B_xw, C_zx + D_zu Kx, 0) (eq. 7)."""
    return StateSpace(plant.A + plant.B @ Kx, plant.B_xw, plant.C_zx + plant.D_zu @ Kx,
                      np.zeros((plant.m_z, plant.m_w)), plant.Ts)


def _sym_sqrt(M: np.ndarray, name: str) -> np.ndarray:
    w, V = np.linalg.eigh(0.5 * (M + M.T))
    if w.max() <= 0.0:
        raise SynthesisError(f"scaling: {name} covariance is zero")
    w = np.maximum(w, 1e-12 * w.max())
    return (V * np.sqrt(w)) @ V.T


@dataclass(frozen=True)
class _Scaled:
    """The regulation plant in the coordinates of ERRATA 7 and the map back."""

    A: np.ndarray
    B: np.ndarray
    Bw: np.ndarray
    Cz: np.ndarray
    Dz: np.ndarray
    Tx: np.ndarray
    Tu: np.ndarray
    c: float

    def unscale_gain(self, K_hat: np.ndarray) -> np.ndarray:
        return self.Tu @ K_hat @ np.linalg.inv(self.Tx)


def _scale(plant: GeneralisedPlant) -> _Scaled:
    """Scale by the LQR closed loop (ERRATA 7); SynthesisError if no stabilising LQR exists."""
    A, B, Cz, Dz = plant.A, plant.B, plant.C_zx, plant.D_zu
    try:
        X = sla.solve_discrete_are(A, B, Cz.T @ Cz, Dz.T @ Dz, s=Cz.T @ Dz)
    except (np.linalg.LinAlgError, ValueError) as error:
        raise SynthesisError(f"infeasible: (A, B) is not stabilisable or the weighted plant has "
                             f"an unobservable mode on the unit circle ({error})") from None
    K = -np.linalg.solve(Dz.T @ Dz + B.T @ X @ B, B.T @ X @ A + Dz.T @ Cz)
    A_cl = A + B @ K
    if np.abs(np.linalg.eigvals(A_cl)).max() >= 1.0:
        raise SynthesisError("infeasible: (A, B) is not stabilisable (LQR closed loop unstable)")
    P = sla.solve_discrete_lyapunov(A_cl, plant.B_xw @ plant.B_xw.T)
    Tx = _sym_sqrt(P, "state")
    Tu = _sym_sqrt(K @ P @ K.T, "input")
    Tx_inv = np.linalg.inv(Tx)
    c = 1.0 / h2_norm(closed_loop(plant, K))
    return _Scaled(A=Tx_inv @ A @ Tx, B=Tx_inv @ B @ Tu, Bw=Tx_inv @ plant.B_xw,
                   Cz=c * Cz @ Tx, Dz=c * Dz @ Tu, Tx=Tx, Tu=Tu, c=c)


@dataclass
class _Problem:
    """A cvxpy problem built once per (method, sizes) with the plant data as Parameters (DPP)."""

    problem: cp.Problem
    data: dict[str, cp.Parameter]
    Pi: cp.Variable
    Lam: cp.Variable
    gamma2: cp.Expression


def _sym(M: cp.Expression) -> cp.Expression:
    return 0.5 * (M + M.T)


def _bounded_real_lmi(d: dict[str, cp.Parameter], Pi: cp.Variable, Lam: cp.Variable,
                      eta: cp.Variable | cp.Expression) -> cp.Constraint:
    """eq. (32) (ERRATA 3 dimensions): the bounded real LMI (27) after Schur complements and
    the congruence blockdiag(Pi, I, I, I), with Lambda = K Pi; (27) <=> ||T_zw||_inf^2 < eta."""
    n, mw, mz = d["Bw"].shape[0], d["Bw"].shape[1], d["Cz"].shape[0]
    APi = d["A"] @ Pi + d["B"] @ Lam
    CPi = d["Cz"] @ Pi + d["Dz"] @ Lam
    Z = np.zeros
    M = cp.bmat([
        [-Pi, Z((n, mw)), APi.T, CPi.T],
        [Z((mw, n)), -eta * np.eye(mw), d["Bw"].T, Z((mw, mz))],
        [APi, d["Bw"], -Pi, Z((n, mz))],
        [CPi, Z((mz, mw)), Z((mz, n)), -np.eye(mz)],
    ])
    return _sym(M) << 0


@lru_cache(maxsize=32)
def _build(method: str, n: int, mu: int, mw: int, mz: int) -> _Problem:
    """Build the convex problem of one method for the given sizes (cached)."""
    d = {"A": cp.Parameter((n, n), name="A"), "B": cp.Parameter((n, mu), name="B"),
         "Bw": cp.Parameter((n, mw), name="Bw"), "Cz": cp.Parameter((mz, n), name="Cz"),
         "Dz": cp.Parameter((mz, mu), name="Dz")}
    if method == "h2":
        d["BwBw"] = cp.Parameter((n, n), PSD=True, name="BwBw'")  # DPP: no parameter products
    Pi = cp.Variable((n, n), symmetric=True, name="Pi")
    Lam = cp.Variable((mu, n), name="Lambda")
    if method == "h2":
        # ||T_zw||_2^2 <= tr W with Pi >= A_cl Pi A_cl' + Bw Bw' and W >= C_cl Pi C_cl'
        W = cp.Variable((mz, mz), symmetric=True, name="W")
        APi = d["A"] @ Pi + d["B"] @ Lam
        CPi = d["Cz"] @ Pi + d["Dz"] @ Lam
        constraints = [_sym(cp.bmat([[Pi - d["BwBw"], APi], [APi.T, Pi]])) >> 0,
                       _sym(cp.bmat([[W, CPi], [CPi.T, Pi]])) >> 0]
        gamma2 = cp.trace(W)
    elif method == "hinf":
        eta = cp.Variable(name="eta")
        constraints = [_bounded_real_lmi(d, Pi, Lam, eta)]
        gamma2 = eta
    elif method == "anisotropic":
        d["shrink"] = cp.Parameter(nonneg=True, name="exp(-2a/m_w)")
        eta = cp.Variable(name="eta")
        Psi = cp.Variable((mw, mw), symmetric=True, name="Psi")
        Zl = cp.Variable((mw, mw), name="Z")
        t = cp.Variable(nonneg=True, name="t")
        constraints = [
            _bounded_real_lmi(d, Pi, Lam, eta),                                  # eq. (32)
            # eq. (31) (D = 0, ERRATA 4): Psi <= eta I - Bw' Pi^{-1} Bw, i.e. (29)
            _sym(cp.bmat([[eta * np.eye(mw) - Psi, d["Bw"].T], [d["Bw"], Pi]])) >> 0,
            Psi >> 0,                                                            # eq. (33)
            # (det Psi)^{1/m} >= t (docs/theory.md conic form), Z lower triangular
            _sym(cp.bmat([[Psi, Zl], [Zl.T, cp.diag(cp.diag(Zl))]])) >> 0,
            t <= cp.geo_mean(cp.diag(Zl)),  # exact SOC tower for rational weights 1/m
        ]
        if mw > 1:
            constraints.append(cp.upper_tri(Zl) == 0)
        # eq. (28): eta - e^{-2a/m} (det Psi)^{1/m} <= gamma^2, minimised (eq. 35)
        gamma2 = eta - d["shrink"] * t
    else:
        raise ValueError(f"method: must be one of h2, hinf, anisotropic, got {method!r}")
    problem = cp.Problem(cp.Minimize(gamma2), constraints)
    return _Problem(problem, d, Pi, Lam, gamma2)


def _closed_loop_norms(plant: GeneralisedPlant, Kx: np.ndarray, a: float) -> dict[str, float]:
    """h2, hinf and anisotropic (at a) norms of the closed loop; ValueError if the
    anisotropic norm at a is beyond double precision (reported only as an interval)."""
    cl = closed_loop(plant, Kx)
    hinf = hinf_norm(cl)[0]
    aniso = anisotropic_norm(cl, a, hinf)
    if not aniso.resolved:
        low, high = aniso.interval
        raise ValueError(f"a: {a} is too large to resolve the anisotropic norm in double "
                         f"precision (it lies in [{low:.10g}, {high:.10g}])")
    return {"h2": h2_norm(cl), "hinf": hinf, "anisotropic": aniso.value}


def _check_a(a: float) -> float:
    a = float(a)
    if not (math.isfinite(a) and a >= 0.0):
        raise ValueError(f"a: mean anisotropy level must be finite and >= 0, got {a}")
    return a


def design(plant: GeneralisedPlant, method: str, a: float = 0.25) -> SynthesisResult:
    """Solve one method's problem, map the gain back, verify it (see module docstring)."""
    a = _check_a(a)
    start = time.perf_counter()
    scaled = _scale(plant)
    built = _build(method, plant.n_x, plant.m_u, plant.m_w, plant.m_z)
    for name in ("A", "B", "Bw", "Cz", "Dz"):
        built.data[name].value = getattr(scaled, name)
    if method == "h2":
        built.data["BwBw"].value = scaled.Bw @ scaled.Bw.T
    if method == "anisotropic":
        built.data["shrink"].value = math.exp(-2.0 * a / plant.m_w)
    iterations, solve_s, reasons = 0, 0.0, []   # why each pass's gain was refused
    for options in _PASSES:
        try:
            with warnings.catch_warnings():
                # geo_mean's weights 1/m are rational: its SOC representation is exact
                warnings.filterwarnings("ignore", message="geo_mean is being approximated")
                # an inaccurate status is handled below: retried with the next settings
                warnings.filterwarnings("ignore", message="Solution may be inaccurate")
                # warm_start=False: a fresh Clarabel solver each time; cvxpy's warm start
                # would update the previous solver, keeping its settings (a tight pass of an
                # earlier design) and its numerics: the gain would depend on what ran before
                built.problem.solve(solver=cp.CLARABEL, warm_start=False, **options)
        except cp.error.SolverError as error:
            raise SynthesisError(f"{method}: solver failed ({error})") from None
        stats = built.problem.solver_stats
        iterations += int(stats.num_iters or 0)
        solve_s += float(stats.solve_time or 0.0)
        status = built.problem.status
        if status in (cp.INFEASIBLE, cp.UNBOUNDED, cp.INFEASIBLE_INACCURATE,
                      cp.UNBOUNDED_INACCURATE):
            raise SynthesisError(f"{method}: infeasible (status {status}) for this plant, "
                                 f"weights and a = {a}")
        if status != cp.OPTIMAL:
            reasons.append(f"problem not solved to optimality (status {status})")
            continue
        gamma = math.sqrt(max(float(built.gamma2.value), 0.0)) / scaled.c
        K_hat = built.Lam.value @ np.linalg.inv(built.Pi.value)   # eq. (34)
        Kx = scaled.unscale_gain(K_hat)
        try:
            norms = _closed_loop_norms(plant, Kx, a)
        except ValueError as error:
            reasons.append(f"closed loop of the returned gain is not usable ({error})")
            continue
        error_rel = abs(norms[method] - gamma) / norms[method]
        if error_rel <= TOLERANCE[method]:
            Kr = plant.tracking_gain(Kx)                               # ERRATA 6
            return SynthesisResult(method=method, a=a, Kx=Kx, Kr=Kr, gamma=gamma,
                                   status=status, iterations=iterations, solve_s=solve_s,
                                   wall_s=time.perf_counter() - start, norms=norms)
        reasons.append(f"gamma {gamma:.10g} disagrees with the closed loop's {method} norm "
                       f"{norms[method]:.10g} (relative {error_rel:.2e} > {TOLERANCE[method]:.0e})")
    hint = (" (large a approaches hinf_design, a -> 0 approaches h2_design)"
            if method == "anisotropic" else "")
    message = "; ".join(dict.fromkeys(reasons))   # every distinct reason, pass by pass
    raise SynthesisError(f"{method}: no verified gain for a = {a}: {message}{hint}")


def h2_design(plant: GeneralisedPlant, a: float = 0.25) -> SynthesisResult:
    """H2-optimal state feedback: min ||T_zw||_2 (equals the discrete LQR gain)."""
    return design(plant, "h2", a)


def hinf_design(plant: GeneralisedPlant, a: float = 0.25) -> SynthesisResult:
    """H-infinity-optimal state feedback: min ||T_zw||_inf (discrete bounded real lemma)."""
    return design(plant, "hinf", a)


def anisotropic_design(plant: GeneralisedPlant, a: float) -> SynthesisResult:
    """gamma-optimal anisotropic state feedback at mean anisotropy level a (eqs. 28, 31-35).

    At a = 0 the infimum of (35) is approached only as eta -> infinity (it is not attained),
    so a = 0 returns its limit: the H2 design with gamma = ||T_zw||_2 / sqrt(m_w).
    """
    if _check_a(a) == 0.0:
        h2 = design(plant, "h2", 0.0)
        return replace(h2, method="anisotropic", gamma=h2.gamma / math.sqrt(plant.m_w))
    return design(plant, "anisotropic", a)
