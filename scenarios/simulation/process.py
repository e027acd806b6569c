"""The process disturbance of eq. 1 on the MuJoCo robot: ``x_{k+1} = A x_k + B u_k + B_xw w_k``
realised physically, as platform wrenches.

Over one control period the platform's response to an extra acceleration ``a(t)`` is, to
first order, ``dx' = J dx + [0; I] a`` with ``J = [[0, I], [d(f + g u)/dy, d(f + g u)/dy']]``
the Jacobian of eq. 36 at the current state and torque (central differences of
``MovingSlide.dynamics``; the state-dependent form ``[[0, I], [0, N]]`` of eq. 37 is not a
Jacobian and leaves a first-order error, up to 0.2 |w| in psi', from g(y) u). A wrench ``F`` on the
platform joints (x, y, psi) gives the reduced generalised force ``S' [F; 0] = F`` (the
platform rows of S are the identity), hence the acceleration ``a = M_y^{-1} F`` with the
robot's own reduced mass matrix ``M_y = S' M S`` (Pinocchio's CRBA on the open tree).

One wrench held over Ts changes the velocity by ``v`` but also the position, by about
``Ts v / 2``; it cannot realise a position row of ``B_xw w`` alone. So w is realised as a
*wrench pulse pair*: ``F1`` over the first half of Ts, ``F2`` over the second. With
``h = Ts/2``, ``Phi = e^{Ac h}`` and ``Gamma = int_0^h e^{Ac s} ds [0; I]``,

    dx(Ts) = Phi Gamma a1 + Gamma a2 = [Phi Gamma, Gamma] [a1; a2],

a 6 x 6 system (for the double integrator its determinant per axis is h^3, never 0) solved for
``[Phi Gamma, Gamma] [a1; a2] = B_xw w``; then ``F_i = M_y a_i``. Both the position and the
velocity rows of ``B_xw w`` are met to first order in w (tested against MuJoCo).
"""

from __future__ import annotations

import numpy as np
import pinocchio as pin
import scipy.linalg

from robot import MovingSlide
from robot.kinematics import jacobian_from


def reduced_mass_matrix(slide: MovingSlide, y: np.ndarray) -> np.ndarray:
    """M_y = S' M S (3, 3) at pose y: the platform-space mass matrix of the closed chains."""
    kinematics = slide.kinematics
    chains = kinematics.checked(y)
    q = np.array([*y] + [a for chain in chains for a in (chain.theta1, chain.theta2)])
    S = jacobian_from(chains, kinematics.l1, kinematics.l2)              # (11, 3): q' = S y'
    M = pin.crba(slide.model, slide.data, q)
    M = np.triu(M) + np.triu(M, 1).T                                     # CRBA fills the upper triangle
    return S.T @ M @ S


JACOBIAN_STEPS = (1e-6, 1e-6, 1e-5, 1e-5, 1e-5, 1e-4)  # [m, m, rad, m/s, m/s, rad/s]


class WrenchRealisation:
    """``B_xw w`` -> the wrench pulse pair (F1, F2) over the two halves of Ts (module docstring)."""

    def __init__(self, slide: MovingSlide, B_xw: np.ndarray, Ts: float) -> None:
        self.slide = slide
        self.B_xw = np.asarray(B_xw, dtype=float)
        self.half = 0.5 * Ts
        self._block = np.zeros((9, 9))
        self._block[3:6, 6:] = np.eye(3)

    def jacobian(self, y: np.ndarray, yd: np.ndarray, u: np.ndarray) -> np.ndarray:
        """J (6, 6) of x' = (y', f(y, y') + g(y) u) at (y, y', u), by central differences."""
        def acceleration(x: np.ndarray) -> np.ndarray:
            f, g = self.slide.dynamics(x[:3], x[3:])
            return f + g @ u
        x = np.concatenate((y, yd))
        J = np.zeros((6, 6))
        J[:3, 3:] = np.eye(3)
        for i, h in enumerate(JACOBIAN_STEPS):
            e = np.zeros(6)
            e[i] = h
            J[3:, i] = (acceleration(x + e) - acceleration(x - e)) / (2 * h)
        return J

    def pulse_matrix(self, y: np.ndarray, yd: np.ndarray, u: np.ndarray) -> np.ndarray:
        """[Phi Gamma, Gamma] (6, 6): the state change over Ts of accelerations (a1, a2)."""
        block = self._block.copy()
        block[:6, :6] = self.jacobian(y, yd, u)
        E = scipy.linalg.expm(block * self.half)
        Phi, Gamma = E[:6, :6], E[:6, 6:]
        return np.hstack((Phi @ Gamma, Gamma))

    def wrenches(self, y: np.ndarray, yd: np.ndarray, u: np.ndarray, w: np.ndarray) -> np.ndarray:
        """(2, 3): F1 over [t_k, t_k + Ts/2), F2 over the rest [N, N, N m], with torques u held."""
        a = np.linalg.solve(self.pulse_matrix(y, yd, u), self.B_xw @ w).reshape(2, 3)
        return a @ reduced_mass_matrix(self.slide, y)                   # F_i = M_y a_i (M_y symmetric)
