"""H2-optimal state feedback: min ||T_zw||_2 (equals the discrete LQR gain)."""

from __future__ import annotations

import cvxpy as cp
import numpy as np

from synthesis.lmi import sym

NORM = "h2"
TOLERANCE = 1e-4


def parameters(n: int, mu: int, mw: int, mz: int) -> dict[str, cp.Parameter]:
    return {"BwBw": cp.Parameter((n, n), PSD=True, name="BwBw'")}  # DPP: no parameter products


def problem(d: dict[str, cp.Parameter], Pi: cp.Variable, Lam: cp.Variable
            ) -> tuple[list[cp.Constraint], cp.Expression]:
    """||T_zw||_2^2 <= tr W with Pi >= A_cl Pi A_cl' + Bw Bw' and W >= C_cl Pi C_cl'."""
    mz = d["Cz"].shape[0]
    W = cp.Variable((mz, mz), symmetric=True, name="W")
    APi = d["A"] @ Pi + d["B"] @ Lam
    CPi = d["Cz"] @ Pi + d["Dz"] @ Lam
    constraints = [sym(cp.bmat([[Pi - d["BwBw"], APi], [APi.T, Pi]])) >> 0,
                   sym(cp.bmat([[W, CPi], [CPi.T, Pi]])) >> 0]
    return constraints, cp.trace(W)


def values(scaled, a: float, m_w: int) -> dict[str, np.ndarray]:
    return {"BwBw": scaled.Bw @ scaled.Bw.T}
