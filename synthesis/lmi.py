"""LMIs shared by the synthesis methods (cvxpy)."""

from __future__ import annotations

import cvxpy as cp
import numpy as np


def sym(M: cp.Expression) -> cp.Expression:
    """The symmetric part of M: cvxpy's ``>>`` needs a symmetric expression."""
    return 0.5 * (M + M.T)


def bounded_real_lmi(d: dict[str, cp.Parameter], Pi: cp.Variable, Lam: cp.Variable,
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
    return sym(M) << 0
