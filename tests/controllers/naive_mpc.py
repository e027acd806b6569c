"""Eq. 15 and the constrained horizon QP written out with explicit matrices: the independent
computations the fast MPC is tested against."""

from __future__ import annotations

import cvxpy as cp
import numpy as np

from controllers import MPCSettings

C = np.hstack([np.eye(3), np.zeros((3, 3))])


def horizon_matrices(s: MPCSettings, A, B, r) -> tuple[np.ndarray, ...]:
    """F_p,k, G_p,k (eq. 12), Q_Y, Q_U (eq. 9) and R_{k+1}, each built entry by entry."""
    Np = s.horizon
    F = np.vstack([C @ np.linalg.matrix_power(A, i) for i in range(1, Np + 1)])
    G = np.zeros((3 * Np, 4 * Np))
    for i in range(Np):
        for j in range(i + 1):
            G[3 * i:3 * i + 3, 4 * j:4 * j + 4] = C @ np.linalg.matrix_power(A, i - j) @ B
    QY = np.kron(np.eye(Np), np.asarray(s.Qy) * (np.eye(3) if np.ndim(s.Qy) == 0 else 1.0))
    QU = np.kron(np.eye(Np), np.asarray(s.Qu) * (np.eye(4) if np.ndim(s.Qu) == 0 else 1.0))
    R = (r[1:] if s.preview else np.tile(r[1], (Np, 1))).ravel()
    return F, G, QY, QU, R


def naive_plan(s: MPCSettings, A, B, x, r) -> np.ndarray:
    """The whole unconstrained minimiser U_k of eq. 9 by np.linalg.solve of the normal equations (eq. 15)."""
    F, G, QY, QU, R = horizon_matrices(s, A, B, r)
    W = QY.T @ QY
    return np.linalg.solve(G.T @ W @ G + QU.T @ QU, G.T @ W @ (R - F @ x))


def naive_first_move(s: MPCSettings, A, B, x, r) -> np.ndarray:
    """Eq. 15 with explicit F_p,k, G_p,k (eq. 12), Q_Y, Q_U and np.linalg.solve."""
    return naive_plan(s, A, B, x, r)[:4]                           # M U_k (eq. 16)


def cvxpy_plan(s: MPCSettings, A, B, x, r, u_prev) -> np.ndarray:
    """The constrained horizon QP (box on u, bounds on delta u) by cvxpy + Clarabel.

    The cost is divided by Q_u^2 (a scalar: the minimiser is unchanged) so that Clarabel's
    tolerances act on numbers of order one.
    """
    F, G, QY, QU, R = horizon_matrices(s, A, B, r)
    n = G.shape[1]
    U = cp.Variable(n)
    scale = float(np.mean(np.diag(QU)) ** 2)
    cost = (cp.sum_squares(QY @ (F @ x + G @ U - R)) + cp.sum_squares(QU @ U)) / scale
    constraints = []
    if s.torque_limit is not None:
        constraints.append(cp.abs(U) <= np.tile(s.torque_limit, s.horizon))
    if s.torque_rate_limit is not None:
        delta = U - cp.hstack([u_prev, U[:-4]])
        constraints.append(cp.abs(delta) <= np.tile(s.torque_rate_limit, s.horizon) * s.Ts)
    cp.Problem(cp.Minimize(cost), constraints).solve(solver=cp.CLARABEL, tol_gap_abs=1e-12, tol_gap_rel=1e-12,
                                                     tol_feas=1e-12)
    return U.value
