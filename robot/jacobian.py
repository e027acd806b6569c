"""Exact discrete Jacobian of the closed-chain dynamics over one sampling period (beyond the paper).

The paper's state-dependent form (eqs. 37-38) writes y'' = N(y, y') y' + g(y) u, so its A has
A21 = 0 and A22 = e^{N Ts}; the Jacobian of the map x_k -> x_{k+1} has d y''/d y != 0 (the
inertia and the loops change with the pose) and d y''/d y' = 2 N (f is quadratic in y').

This module linearises about the current state x_k = (y_k, y'_k) and the torque u_{k-1}
applied last, exactly (no finite difference):

1. The closed-chain dynamics in the tree coordinates q (robot.kinematics) with the loops as
   constraints c(q) = 0 (per chain: base + L1 e(theta1) + L2 e(theta1 + theta2) - p - R(psi) a = 0),

       M(q) q'' + h(q, q') = B_act u + J_c(q)' lambda,   J_c q'' + gamma(q, q') = 0,

   J_c = dc/dq, gamma = (d(J_c q')/dq) q'. Every term of c is a rotating vector R(w.q) rho, so
   J_c, gamma and their derivatives are closed-form (derivatives of R are quarter turns).
2. Differentiating both equations (implicit function theorem on the KKT system) with
   Pinocchio's RNEA derivatives d(M a + h)/dq, d(M a + h)/dq' at the solution (q'', lambda)
   gives the response (delta q'', delta lambda) to (delta q, delta q', delta u).
3. Reduced to the platform, y = q[:3]: perturbations stay on the constraint manifold,
   delta q = S delta y, delta q' = S delta y' + T delta y with S = dq/dy and T = d(S y')/dy
   (from J_c S = 0 and the derivative of J_c q' = 0), so that
   Jc = [[0, I], [dy''/dy, dy''/dy']], Bc = [0; g].
4. Zero-order hold of the affine model x' = c_0 + Jc (x - x_k) + Bc (u - u_{k-1}),
   c_0 = (y'_k, y''(x_k, u_{k-1})), over Ts: one exponential of the (11 x 11) matrix
   [[Jc, Bc, c_0], [0, 0, 0]] Ts gives A = e^{Jc Ts}, B = int_0^Ts e^{Jc s} ds Bc and the
   model's next state x_{k+1} = x_k + int_0^Ts e^{Jc s} ds c_0 at u = u_{k-1}.

The MPC (controllers.mpc, model = "jacobian") predicts affinely with it:
x_{j+1} = x_{k+1} + A (x_j - x_k) + B (u_j - u_{k-1}).
The ZOH of the linearisation at x_k differs from the Jacobian of the true flow by O(Ts^2)
terms (the Jacobian changes along the period); tests/robot/test_jacobian.py measures both
models against a centred finite difference of the MuJoCo RK4 map.
"""

from __future__ import annotations

import math

import numpy as np
import pinocchio as pin
import scipy.linalg
from scipy.linalg import lapack

from moving_slide.errors import BadInput
from robot.kinematics import CRANKS, NQ, as_array
from robot.parameters import N_CHAINS
from robot.slide import MovingSlide

_NL = 2 * N_CHAINS            # loop constraints: two per chain (the plane)


class JacobianModel:
    """Exact continuous and discrete Jacobians of the Moving Slide's dynamics (see the module doc).

    Examples
    --------
    >>> import numpy as np
    >>> from robot import MovingSlide
    >>> model = JacobianModel(MovingSlide())
    >>> A, B, x_next = model.discrete(np.zeros(3), np.array([0.1, 0.0, 0.0]), np.zeros(4), 0.01)
    >>> A.shape, B.shape, round(float(x_next[0]), 6)
    ((6, 6), (6, 4), 0.001)
    """

    def __init__(self, slide: MovingSlide) -> None:
        self.slide = slide
        params = slide.params
        self._model = slide.model
        self._data = self._model.createData()
        self._actuation = np.zeros((NQ, len(CRANKS)))
        self._actuation[CRANKS, np.arange(len(CRANKS))] = 1.0
        # the rotating terms R(w_t . q) rho_t of the loops, three per chain (crank, distal, pin):
        # W (12, 11) holds the w_t, rho (12, 2) the rho_t; term t sits in rows 2 i, 2 i + 1 of c
        W, rho = np.zeros((3 * N_CHAINS, NQ)), np.zeros((3 * N_CHAINS, 2))
        for i in range(N_CHAINS):
            crank, elbow = 3 + 2 * i, 4 + 2 * i
            W[3 * i, crank] = W[3 * i + 1, [crank, elbow]] = W[3 * i + 2, 2] = 1.0
            rho[3 * i:3 * i + 3] = ((params.crank_length, 0.0), (params.distal_length, 0.0),
                                    [-a for a in params.pin(i)])
        self._W, self._rho = W, rho
        terms = np.arange(3 * N_CHAINS)
        self._place = (np.stack((2 * (terms // 3), 2 * (terms // 3) + 1)).T.ravel(), np.repeat(terms, 2))
        self._translation = np.tile(np.eye(2), (N_CHAINS, 1))      # d c / d (x, y) = -I per chain
        self._kkt = np.zeros((NQ + _NL, NQ + _NL))                  # [[M, -J_c'], [J_c, 0]]
        self._augmented = np.zeros((11, 11))                        # [[Jc, Bc, c_0], [0, 0, 0]]

    def acceleration(self, y: np.ndarray, yd: np.ndarray, u: np.ndarray) -> np.ndarray:
        """y'' (3,) = f(y, y') + g(y) u of eq. 36, from the constrained dynamics (a check of robot.slide)."""
        q, v, geometry = self._state(y, yd)
        return self._solve(q, v, as_array(u, "u", (4,)), geometry)[0][:3]

    def continuous(self, y: np.ndarray, yd: np.ndarray, u: np.ndarray
                   ) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
        """Jc (6, 6), Bc (6, 4) and c_0 = (y', y'') (6,) of the dynamics linearised at (y, y', u)."""
        q, v, geometry = self._state(y, yd)
        P, Pp, wv, S, T = geometry
        qdd, lam, lu, piv = self._solve(q, v, as_array(u, "u", (4,)), geometry)
        W = self._W
        dtau_dq, dtau_dv, _ = pin.computeRNEADerivatives(self._model, self._data, q, v, qdd)
        dforce = W.T @ ((P.T @ lam)[:, None] * W)                   # -d(J_c' lambda)/dq
        dacc_dq = -(P * (W @ qdd) + Pp * (wv * wv)) @ W             # d(J_c q'' + gamma)/dq
        dgamma_dv = (-2.0 * P * wv) @ W                             # d gamma / dq'
        # right-hand sides of the differentiated KKT system for delta = (y | y' | u)
        rhs = np.empty((NQ + _NL, 10))
        rhs[:NQ, :3] = -(dtau_dq + dforce) @ S - dtau_dv @ T
        rhs[:NQ, 3:6] = -dtau_dv @ S
        rhs[:NQ, 6:] = self._actuation
        rhs[NQ:, :3] = -dacc_dq @ S - dgamma_dv @ T
        rhs[NQ:, 3:6] = -dgamma_dv @ S
        rhs[NQ:, 6:] = 0.0
        response, info = lapack.dgetrs(lu, piv, rhs)               # delta q'' (and lambda) per column
        if info != 0:
            raise np.linalg.LinAlgError(f"solve with the constrained-dynamics KKT matrix failed (info={info})")
        Jc = np.zeros((6, 6))
        Jc[:3, 3:] = np.eye(3)
        Jc[3:] = response[:3, :6]
        Bc = np.vstack((np.zeros((3, 4)), response[:3, 6:]))
        return Jc, Bc, np.concatenate((v[:3], qdd[:3]))

    def discrete(self, y: np.ndarray, yd: np.ndarray, u: np.ndarray, Ts: float
                 ) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
        """A (6, 6), B (6, 4) and the model's x_{k+1} (6,) over Ts at (y, y', u) held (ZOH, step 4)."""
        if not (isinstance(Ts, (int, float)) and math.isfinite(Ts) and Ts > 0.0):
            raise BadInput(f"Ts = {Ts!r}: must lie in (0, inf) s")
        Jc, Bc, c0 = self.continuous(y, yd, u)
        w = self._augmented
        w[:6, :6], w[:6, 6:10], w[:6, 10] = Jc, Bc, c0
        e = scipy.linalg.expm(w * Ts)
        x_next = np.concatenate((y, c0[:3])) + e[:6, 10]
        return e[:6, :6], e[:6, 6:10], x_next

    # ------------------------------------------------------------------ the constrained system
    def _state(self, y: np.ndarray, yd: np.ndarray) -> tuple[np.ndarray, np.ndarray, tuple[np.ndarray, ...]]:
        """q, q' = S y' and the geometry (P, J P, w . q', S, T) at a checked pose.

        P (8, 12), J P: the terms' p_t = R(w_t . q) rho_t and dp_t / d angle placed in their
        chain's rows; S = dq/dy from J_c S = 0; T = d(S y')/dy from d(J_c q')/dq S + J_c T = 0.
        """
        y, yd = as_array(y, "y", (3,)), as_array(yd, "yd", (3,))
        chains = self.slide.kinematics.checked(y)                  # ValueError near a singularity
        q = np.array([*y] + [a for ch in chains for a in (ch.theta1, ch.theta2)])
        angle = self._W @ q
        c, s = np.cos(angle), np.sin(angle)
        rho = self._rho
        p = np.stack((c * rho[:, 0] - s * rho[:, 1], s * rho[:, 0] + c * rho[:, 1]), axis=1)
        P, Pp = np.zeros((_NL, 3 * N_CHAINS)), np.zeros((_NL, 3 * N_CHAINS))
        P[self._place] = p.ravel()
        Pp[self._place] = np.stack((-p[:, 1], p[:, 0]), axis=1).ravel()
        Jc = Pp @ self._W
        Jc[:, :2] -= self._translation
        lu, piv, info = lapack.dgetrf(Jc[:, 3:])                   # the chains' block diagonal (8, 8)
        if info != 0:
            raise np.linalg.LinAlgError(f"the loop Jacobian is singular at y = {y} (info={info})")
        S = np.vstack((np.eye(3), -lapack.dgetrs(lu, piv, Jc[:, :3])[0]))
        v = S @ yd
        wv = self._W @ v
        dJv = (-P * wv) @ self._W                                   # d(J_c q')/dq at fixed q'
        T = np.vstack((np.zeros((3, 3)), -lapack.dgetrs(lu, piv, dJv @ S)[0]))
        return q, v, (P, Pp, wv, S, T)

    def _solve(self, q: np.ndarray, v: np.ndarray, u: np.ndarray, geometry: tuple[np.ndarray, ...]
               ) -> tuple[np.ndarray, np.ndarray, np.ndarray, np.ndarray]:
        """q'' (11,), lambda (8,) and the LU factors of the KKT matrix [[M, -J_c'], [J_c, 0]] at (q, q', u)."""
        P, Pp, wv, _, _ = geometry
        model, data = self._model, self._data
        kkt = self._kkt
        kkt[:NQ, :NQ] = pin.crba(model, data, q)                    # M, both triangles (Pinocchio 4)
        bias = pin.rnea(model, data, q, v, np.zeros(NQ))            # h(q, q')
        Jc = Pp @ self._W
        Jc[:, :2] -= self._translation
        kkt[:NQ, NQ:] = -Jc.T
        kkt[NQ:, :NQ] = Jc
        gamma = -P @ (wv * wv)                                      # (d(J_c q')/dq) q'
        lu, piv, info = lapack.dgetrf(kkt)
        if info != 0:
            raise np.linalg.LinAlgError(f"the constrained-dynamics KKT matrix is singular (info={info})")
        sol, _ = lapack.dgetrs(lu, piv, np.concatenate((self._actuation @ u - bias, -gamma)))
        return sol[:NQ], sol[NQ:], lu, piv

