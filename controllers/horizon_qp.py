"""The constrained MPC's horizon QP: torque box and torque-rate bounds on U_k (daqp).

With the scaled prediction matrix G~ = Q_Y G_p,k Q_U^-1 and e~ = Q_Y (R_{k+1} - F_p,k x_k)
(controllers.mpc), the cost of eq. 9 in the torques U = (u_k, ..., u_{k+Np-1}) [N m] is

    J(U) = ||G~ Q_U U - e~||^2 + ||Q_U U||^2 = U' H U - 2 U' Q_U' G~' e~ + const,
    H = Q_U' (G~' G~ + I) Q_U,

minimised subject to |u_{k+j}| <= torque_limit (per drive) and, with a rate limit rho,
|u_{k+j} - u_{k+j-1}| <= rho Ts for j = 0..Np-1, where u_{k-1} is the last applied torque.

Scaling: Q_u^2 = 1e-8 puts H's entries near 1e-8, where daqp's absolute tolerances (dual
1e-12, zero 1e-11) would mean nothing. The QP handed to daqp is J / c with c the mean of
diag(H) (so the scaled Hessian has unit mean diagonal, trace = 4 Np; with Q_U = q I the
factor q^2 is left out before that) and the variables stay
torques in N m, so the primal tolerance (1e-6 default, set here to PRIMAL_TOL) is in N m on
both the box and the rate rows. The minimiser is unchanged by the scalar c.

The returned torques are clipped onto the box (daqp meets it to PRIMAL_TOL; the clip moves
them by no more), so the drives never see a torque beyond the limit.

Feasibility: u_{k+j} = u_{k-1} for every j meets the rate bounds, and it meets the box
whenever |u_{k-1}| <= torque_limit. The previous torque is the controller's own output (0
after a reset), which satisfies the box, so the QP is always feasible; if the caller's
u_{k-1} lies outside the box with a rate limit set, ``solve`` raises ValueError before
calling the solver, and any other daqp failure raises RuntimeError (never a silent guess).

Warm start: the active set of the previous step, shifted one block along the horizon (the
receding horizon moves the plan by one step; the last block repeats), as daqp's ``sense``
flags (1: active upper bound, 3: active lower bound).
"""

from __future__ import annotations

import functools

import daqp
import numpy as np

from controllers.base import NU
from moving_slide.errors import BadInput

PRIMAL_TOL = 1e-9        # N m: bound violation daqp may leave on u and on delta u
_ACTIVE_UPPER, _ACTIVE_LOWER = 1, 3   # daqp sense flags: ACTIVE, ACTIVE | LOWER
_SETTINGS = {"primal_tol": PRIMAL_TOL, "eps_prox": 0.0}   # H is positive definite: no proximal term


def block_toeplitz(g: np.ndarray, horizon: int) -> np.ndarray:
    """G~ (3 Np, 4 Np) from its first block column g (3 Np, 4): G~[a, b] = g_{a-b}, a >= b."""
    rows = g.shape[0]
    padded = np.zeros((2 * rows, NU))                  # zeros, then g: row a - 3 b (+ 3 Np) of it
    padded[rows:] = g
    return padded[_toeplitz_rows(rows, horizon)].reshape(rows, NU * horizon)


@functools.cache
def _toeplitz_rows(rows: int, horizon: int) -> np.ndarray:
    a, b = np.indices((rows, horizon))
    return a - (rows // horizon) * b + rows


class ToeplitzTranspose:
    """G~' z (Np, 4) without forming G~: block j is sum_m g_m' z_{j+m}, one product of the Hankel
    stack of z (a fixed strided view of a zero-padded buffer, (Np, 3 Np)) with g (3 Np, 4)."""

    def __init__(self, horizon: int, rows: int = 3) -> None:
        self._padded = np.zeros((2 * horizon, rows))     # z, then zeros
        step = self._padded.strides[0]
        self._hankel = np.lib.stride_tricks.as_strided(self._padded, (horizon, rows * horizon), (step, step // rows),
                                                       writeable=False)

    def __call__(self, g: np.ndarray, z: np.ndarray) -> np.ndarray:
        self._padded[:self._hankel.shape[0]] = z.reshape(self._hankel.shape[0], -1)
        return self._hankel @ g


class HorizonQP:
    """Box- and rate-constrained horizon QP of the MPC, solved by daqp with a warm start.

    ``torque_limit`` (4,) [N m] or None; ``rate_step`` (4,) = torque_rate_limit Ts [N m] or None.
    """

    def __init__(self, horizon: int, torque_limit: np.ndarray | None, rate_step: np.ndarray | None) -> None:
        self.horizon = horizon
        n = NU * horizon
        inf = np.full(n, np.inf)
        self._upper = inf if torque_limit is None else np.tile(torque_limit, horizon)
        self._rate = None if rate_step is None else np.tile(rate_step, horizon)
        # rate rows: D U with (D U)_0 = u_k, (D U)_j = u_{k+j} - u_{k+j-1}
        self._difference = np.eye(n) - np.eye(n, k=-NU) if rate_step is not None else np.zeros((0, n))
        self._sense = np.zeros(n + self._difference.shape[0], dtype=np.intc)
        self._before = np.zeros(n)
        self.active = 0                        # constraints active at the last solution

    def reset(self) -> None:
        self._sense[:] = 0
        self.active = 0

    def feasible(self, U: np.ndarray, u_prev: np.ndarray) -> bool:
        """Does U (4 Np,) meet every bound (exactly, no tolerance)?"""
        if (abs(U) > self._upper).any():
            return False
        if self._rate is None:
            return True
        before = self._before                            # u_{k+j-1}
        before[:NU] = u_prev
        before[NU:] = U[:-NU]
        return not (abs(U - before) > self._rate).any()

    def solve(self, g_full: np.ndarray, e: np.ndarray, Qu: float | np.ndarray, u_prev: np.ndarray) -> np.ndarray:
        """Minimiser U (4 Np,) [N m] of J subject to the bounds.

        g_full: G~ (3 Np, 4 Np); e: e~ (3 Np,); Qu: Q_U (4 Np, 4 Np) block diagonal, or the q of Q_U = q I.
        """
        n = NU * self.horizon
        if isinstance(Qu, float):                       # H = q^2 (G~'G~ + I), f = -q G~' e~
            H = g_full.T @ g_full
            H.flat[::n + 1] += 1.0
            f = -(g_full.T @ e) / Qu
        else:
            GQ = g_full @ Qu
            H = GQ.T @ GQ + Qu.T @ Qu                   # Q_U' (G~'G~ + I) Q_U
            f = -(GQ.T @ e)
        c = np.trace(H) / n                             # unit mean diagonal after scaling
        H /= c
        f /= c
        upper, lower = self._upper, -self._upper
        if self._rate is not None:
            if np.any(np.abs(u_prev) > self._upper[:NU]):
                raise BadInput(f"previous torque u_(k-1) = {u_prev.tolist()} lies outside the torque limit "
                                 f"{self._upper[:NU].tolist()} N m: the rate and box bounds cannot both hold")
            shift = np.zeros(n)
            shift[:NU] = u_prev
            upper = np.concatenate((upper, self._rate + shift))
            lower = np.concatenate((lower, -self._rate + shift))
        A = self._difference
        # a bound of +-inf (no torque limit) is kept: daqp treats it as never active
        U, _, exitflag, info = daqp.solve(H, f, A, upper, lower, self._sense, **_SETTINGS)
        if exitflag != 1:
            raise RuntimeError(f"daqp failed on the constrained MPC QP (exitflag {exitflag}, "
                               f"{info['iterations']} iterations)")
        self._warm_start(info["lam"])
        # daqp meets the box to PRIMAL_TOL; the drives get it exactly (a change <= PRIMAL_TOL)
        return np.clip(U, -self._upper, self._upper)

    def _warm_start(self, lam: np.ndarray) -> None:
        """Active set of this solution, shifted one block, as the next call's sense flags."""
        flags = np.where(lam > 0.0, _ACTIVE_UPPER, np.where(lam < 0.0, _ACTIVE_LOWER, 0)).astype(np.intc)
        self.active = int(np.count_nonzero(flags))
        n = NU * self.horizon
        for part in (slice(0, n), slice(n, len(flags))):
            block = flags[part]
            if block.size:
                shifted = np.concatenate((block[NU:], block[-NU:]))
                self._sense[part] = shifted
