"""The process disturbance of eq. 1 on the MuJoCo robot: ``x_{k+1} = A x_k + B u_k + B_xw w_k``
realised physically, as platform wrenches.

Over one control period the platform's response to an extra acceleration ``a(t)`` is, to
first order, ``dx' = Ac dx + [0; I] a`` with ``Ac = [[0, I], [0, N]]`` the state-dependent form
of eq. 36 at the current state (``MovingSlide.continuous_model``). A wrench ``F`` on the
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


class WrenchRealisation:
    """``B_xw w`` -> the wrench pulse pair (F1, F2) over the two halves of Ts (module docstring)."""

    def __init__(self, slide: MovingSlide, B_xw: np.ndarray, Ts: float) -> None:
        self.slide = slide
        self.B_xw = np.asarray(B_xw, dtype=float)
        self.half = 0.5 * Ts
        self._block = np.zeros((9, 9))
        self._block[3:6, 6:] = np.eye(3)

    def pulse_matrix(self, y: np.ndarray, yd: np.ndarray) -> np.ndarray:
        """[Phi Gamma, Gamma] (6, 6): the state change over Ts of accelerations (a1, a2)."""
        block = self._block.copy()
        block[:6, :6] = self.slide.continuous_model(y, yd)[0]
        E = scipy.linalg.expm(block * self.half)
        Phi, Gamma = E[:6, :6], E[:6, 6:]
        return np.hstack((Phi @ Gamma, Gamma))

    def wrenches(self, y: np.ndarray, yd: np.ndarray, w: np.ndarray) -> np.ndarray:
        """(2, 3): F1 over [t_k, t_k + Ts/2), F2 over the rest [N, N, N m]."""
        a = np.linalg.solve(self.pulse_matrix(y, yd), self.B_xw @ w).reshape(2, 3)
        return a @ reduced_mass_matrix(self.slide, y)                   # F_i = M_y a_i (M_y symmetric)
