"""State-feedback designs as convex problems (cvxpy + Clarabel): each method registered in
:mod:`synthesis.registry` (H2, H-infinity, anisotropic) states its problem in its own module
of :mod:`synthesis.methods`; this module scales, solves, maps back and verifies.

Every design works on the *regulation* plant x+ = A x + B_xw w + B u, z = C_zx x + D_zu u
(ERRATA 6: the tracking formulation of eq. 8 has no strictly feasible point and K_r does not
enter T_zw); the reference gain is then Kr = F - Kx E (unit DC gain, ``GeneralisedPlant``).
The problem is solved in scaled coordinates (ERRATA 7): x = Tx x^, u = Tu u^, z^ = c z, with
Tx Tx' the LQR closed-loop state covariance and Tu Tu' its input covariance, so that the LQR
solution has unit state and input covariance and unit H2 norm. Every returned gain is checked
by the independent analysis of :mod:`synthesis.sysnorm`; disagreement raises SynthesisError.
So does a closed-loop norm that analysis cannot establish: an H-infinity norm on which the
symplectic pencil and the bounded-real Riccati test disagree, or an anisotropic norm at a
level beyond double precision (``AnisotropicNorm.resolved`` False); the message says which,
with both values or the interval.
"""

from __future__ import annotations

import math
import time
import warnings
from dataclasses import dataclass, replace
from functools import lru_cache

import cvxpy as cp
import numpy as np
import scipy.linalg as sla

from moving_slide.errors import BadInput, SynthesisError
from synthesis.plant import GeneralisedPlant
from synthesis.registry import method_module
from synthesis.result import SynthesisResult, closed_loop
from synthesis.sysnorm import anisotropic_norm, h2_norm, hinf_norm, riccati_disagrees

__all__ = ["SynthesisError", "SynthesisResult", "h2_design", "hinf_design",
           "anisotropic_design", "closed_loop", "design"]

# Relative band within which the bounded-real Riccati test must confirm the closed loop's
# H-infinity norm from the symplectic pencil (issue 15); 100 times tighter than each method's TOLERANCE, and
# far wider than the 1e-9 the two reach on the paper plant's closed loops.
HINF_AGREEMENT = 1e-6
# Clarabel settings: its defaults first; if the status is inaccurate or the gain fails the
# check, tighter gaps with more regularisation, then tighter still.
_PASSES = (
    {},
    {"tol_gap_abs": 1e-10, "tol_gap_rel": 1e-10, "tol_feas": 1e-10,
     "static_regularization_constant": 1e-7, "max_iter": 100},
    {"tol_gap_abs": 1e-12, "tol_gap_rel": 1e-12, "tol_feas": 1e-12, "tol_ktratio": 1e-10,
     "max_iter": 200},
)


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


@lru_cache(maxsize=32)
def _build(method: str, n: int, mu: int, mw: int, mz: int) -> _Problem:
    """Build the convex problem of one registered method for the given sizes (cached)."""
    spec = method_module(method)
    d = {"A": cp.Parameter((n, n), name="A"), "B": cp.Parameter((n, mu), name="B"),
         "Bw": cp.Parameter((n, mw), name="Bw"), "Cz": cp.Parameter((mz, n), name="Cz"),
         "Dz": cp.Parameter((mz, mu), name="Dz")}
    d.update(spec.parameters(n, mu, mw, mz))
    Pi = cp.Variable((n, n), symmetric=True, name="Pi")
    Lam = cp.Variable((mu, n), name="Lambda")
    constraints, gamma2 = spec.problem(d, Pi, Lam)
    problem = cp.Problem(cp.Minimize(gamma2), constraints)
    return _Problem(problem, d, Pi, Lam, gamma2)


class _Unverifiable(SynthesisError):
    """The closed loop's norms cannot be established: no solver pass can change that."""


def _closed_loop_norms(plant: GeneralisedPlant, Kx: np.ndarray, a: float) -> dict[str, float]:
    """h2, hinf and anisotropic (at a) norms of the closed loop, each one established:

    - H-infinity by the symplectic pencil, confirmed by the bounded-real Riccati test to
      HINF_AGREEMENT, else _Unverifiable with both values (pencil, Riccati bisection);
    - the anisotropic norm at a resolved (``AnisotropicNorm.resolved``), else _Unverifiable
      with its interval: beyond double precision (docs/theory.md) it is only known to lie there.
    ValueError (e.g. an unstable closed loop) if a norm does not exist."""
    cl = closed_loop(plant, Kx)
    hinf = hinf_norm(cl)[0]
    riccati = riccati_disagrees(cl, hinf, HINF_AGREEMENT)
    if riccati is not None:
        raise _Unverifiable(
            f"the closed loop's H-infinity norm is not confirmed: symplectic pencil "
            f"{hinf:.12g}, Riccati bisection {riccati:.12g} (relative "
            f"{abs(riccati - hinf) / hinf:.2e}, required <= {HINF_AGREEMENT:.0e})")
    aniso = anisotropic_norm(cl, a, hinf)
    if not aniso.resolved:
        low, high = aniso.interval
        raise _Unverifiable(
            f"a: {a} is too large to resolve the closed loop's anisotropic norm in double "
            f"precision: unresolved, it lies in [{low:.10g}, {high:.10g}] (every design "
            f"reports it at its a; use a smaller a)")
    return {"h2": h2_norm(cl), "hinf": hinf, "anisotropic": aniso.value}


def _check_a(a: float) -> float:
    a = float(a)
    if not (math.isfinite(a) and a >= 0.0):
        raise BadInput(f"a: mean anisotropy level must be finite and >= 0, got {a}")
    return a


def design(plant: GeneralisedPlant, method: str, a: float = 0.25) -> SynthesisResult:
    """State-feedback gain of one synthesis method on a generalised plant (eqs. 23-35).

    Solves the method's convex problem on the scaled regulation plant (ERRATA 7), maps the
    gain back, verifies that gamma equals the closed loop's own norm by the independent
    analysis of :mod:`synthesis.sysnorm`, and sets Kr = F - Kx E (ERRATA 6).

    Parameters
    ----------
    plant : GeneralisedPlant
        e.g. ``paper_plant(qy, qu)`` (eqs. 39-41) or a scenario's averaged model
        (``scenarios.simulation.gains.model_plant``).
    method : str
        A registered method (``synthesis.registry.METHODS``): "h2", "hinf", "anisotropic".
    a : float
        Mean anisotropy level >= 0: the design level of "anisotropic", the level at which
        the other methods' anisotropic norm is reported.

    Returns
    -------
    SynthesisResult
        ``Kx`` (m_u, n_x), ``Kr`` (m_u, m_y), ``gamma``, solver status and iterations, and
        the closed loop's ``norms`` ("h2", "hinf", "anisotropic" at ``a``).

    Raises
    ------
    BadInput
        An unknown method or a bad level ``a``.
    SynthesisError
        Infeasible, not solved to optimality, or the gain failed the independent check.

    Examples
    --------
    >>> from synthesis.plant import paper_plant
    >>> result = design(paper_plant(qy=0.05, qu=1e-4), "anisotropic", a=0.25)
    >>> result.Kx.shape, result.Kr.shape
    ((4, 6), (4, 3))
    >>> abs(result.gamma - result.norms["anisotropic"]) <= 1e-5 * result.gamma   # verified
    True
    >>> result.norms["h2"] < design(paper_plant(qy=0.05, qu=1e-4), "hinf").norms["h2"]
    True
    """
    a = _check_a(a)
    spec = method_module(method)
    start = time.perf_counter()
    scaled = _scale(plant)
    built = _build(method, plant.n_x, plant.m_u, plant.m_w, plant.m_z)
    for name in ("A", "B", "Bw", "Cz", "Dz"):
        built.data[name].value = getattr(scaled, name)
    for name, value in spec.values(scaled, a, plant.m_w).items():
        built.data[name].value = value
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
        except _Unverifiable as error:  # a property of the closed loop: retrying cannot help
            raise SynthesisError(f"{method}: no verified gain for a = {a}: {error}") from None
        except ValueError as error:
            reasons.append(f"closed loop of the returned gain is not usable ({error})")
            continue
        error_rel = abs(norms[spec.NORM] - gamma) / norms[spec.NORM]
        if error_rel <= spec.TOLERANCE:
            Kr = plant.tracking_gain(Kx)                               # ERRATA 6
            return SynthesisResult(method=method, a=a, Kx=Kx, Kr=Kr, gamma=gamma,
                                   status=status, iterations=iterations, solve_s=solve_s,
                                   wall_s=time.perf_counter() - start, norms=norms)
        reasons.append(f"gamma {gamma:.10g} disagrees with the closed loop's {spec.NORM} norm "
                       f"{norms[spec.NORM]:.10g} (relative {error_rel:.2e} > {spec.TOLERANCE:.0e})")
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
