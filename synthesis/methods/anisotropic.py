"""gamma-optimal anisotropic state feedback at mean anisotropy level a (eqs. 28, 31-35)."""

from __future__ import annotations

import math

import cvxpy as cp
import numpy as np

from synthesis.lmi import bounded_real_lmi, sym

NORM = "anisotropic"
TOLERANCE = 1e-5


def parameters(n: int, mu: int, mw: int, mz: int) -> dict[str, cp.Parameter]:
    return {"shrink": cp.Parameter(nonneg=True, name="exp(-2a/m_w)")}


def problem(d: dict[str, cp.Parameter], Pi: cp.Variable, Lam: cp.Variable
            ) -> tuple[list[cp.Constraint], cp.Expression]:
    mw = d["Bw"].shape[1]
    eta = cp.Variable(name="eta")
    Psi = cp.Variable((mw, mw), symmetric=True, name="Psi")
    Zl = cp.Variable((mw, mw), name="Z")
    t = cp.Variable(nonneg=True, name="t")
    constraints = [
        bounded_real_lmi(d, Pi, Lam, eta),                                   # eq. (32)
        # eq. (31) (D = 0, ERRATA 4): Psi <= eta I - Bw' Pi^{-1} Bw, i.e. (29)
        sym(cp.bmat([[eta * np.eye(mw) - Psi, d["Bw"].T], [d["Bw"], Pi]])) >> 0,
        Psi >> 0,                                                            # eq. (33)
        # (det Psi)^{1/m} >= t (docs/theory.md conic form), Z lower triangular
        sym(cp.bmat([[Psi, Zl], [Zl.T, cp.diag(cp.diag(Zl))]])) >> 0,
        t <= cp.geo_mean(cp.diag(Zl)),  # exact SOC tower for rational weights 1/m
    ]
    if mw > 1:
        constraints.append(cp.upper_tri(Zl) == 0)
    # eq. (28): eta - e^{-2a/m} (det Psi)^{1/m} <= gamma^2, minimised (eq. 35)
    return constraints, eta - d["shrink"] * t


def values(scaled, a: float, m_w: int) -> dict[str, float]:
    return {"shrink": math.exp(-2.0 * a / m_w)}
