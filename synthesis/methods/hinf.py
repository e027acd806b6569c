"""H-infinity-optimal state feedback: min ||T_zw||_inf (discrete bounded real lemma, eq. 32)."""

from __future__ import annotations

import cvxpy as cp

from synthesis.lmi import bounded_real_lmi

NORM = "hinf"
TOLERANCE = 1e-4


def parameters(n: int, mu: int, mw: int, mz: int) -> dict[str, cp.Parameter]:
    return {}


def problem(d: dict[str, cp.Parameter], Pi: cp.Variable, Lam: cp.Variable
            ) -> tuple[list[cp.Constraint], cp.Expression]:
    eta = cp.Variable(name="eta")
    return [bounded_real_lmi(d, Pi, Lam, eta)], eta


def values(scaled, a: float, m_w: int) -> dict[str, object]:
    return {}
