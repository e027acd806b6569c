"""The drive torque a reference needs: what the simulated robot takes to follow it exactly,
without noise or tracking error (inverse dynamics), so that a torque limit below it can be
refused when the scenario is loaded.

At each sample the platform's equation of motion y'' = f(y, y') + g(y) u (eq. 36, of the
simulated robot: masses scaled, payload on) fixes u up to the drives' one internal-force
direction n (g n = 0; four drives, three degrees of freedom). Damping and friction add the
torques that cancel them: on the cranks d theta' + F sign(theta') directly, on the passive
elbows d_p theta_e' through the loops (S_c' u = S_e' d_p theta_e', S = dq/dy of
robot.kinematics). The torque needed is the smallest largest drive torque over that
direction, min_t max_i |u_i + t n_i|: a convex piecewise-linear function of t whose minimum
lies where two of the lines +-(u_i + t n_i) cross, so it is the least of the maxima at those
crossings (exact, no optimiser).
"""

from __future__ import annotations

import itertools

import numpy as np

from robot import MovingSlide, PlantDifferences, SlideParameters
from robot.kinematics import CRANKS, ELBOWS
from scenarios.definition.trajectory import ReferenceSamples


def least_largest(u: np.ndarray, n: np.ndarray) -> np.ndarray:
    """min over t of max_i |u_i + t n_i| for each row of u, n (N, m)."""
    candidates = [np.zeros(u.shape[0])]
    for i, j in itertools.combinations(range(u.shape[1]), 2):
        for sign in (1.0, -1.0):          # u_i + t n_i = sign (u_j + t n_j)
            slope = n[:, i] - sign * n[:, j]
            safe = np.abs(slope) > 1e-300
            candidates.append(np.where(safe, -(u[:, i] - sign * u[:, j]) / np.where(safe, slope, 1.0), 0.0))
    t = np.stack(candidates, axis=1)                                  # (N, c)
    return np.abs(u[:, None, :] + t[:, :, None] * n[:, None, :]).max(axis=2).min(axis=1)


def drive_torques(params: SlideParameters, differences: PlantDifferences,
                  reference: ReferenceSamples) -> tuple[np.ndarray, np.ndarray]:
    """(u, n), each (N, 4): torques with which the robot ``params`` + ``differences`` follows
    ``reference`` exactly at each sample, and the unit internal-force direction (g n = 0): every
    u + t n does the same."""
    slide = MovingSlide(params, differences)
    S = slide.kinematics.jacobian(reference.y)                        # (N, 11, 3)
    rates = np.einsum("nij,nj->ni", S, reference.yd)                  # q' = S y'
    crank, elbow = rates[:, CRANKS], rates[:, ELBOWS]
    u = np.empty((reference.t.size, 4))
    null = np.empty_like(u)
    for k, (y, yd, ydd) in enumerate(zip(reference.y, reference.yd, reference.ydd)):
        f, g = slide.dynamics(y, yd)
        null[k] = np.linalg.svd(g)[2][-1]                             # g n = 0
        passive = np.linalg.lstsq(S[k, CRANKS].T, S[k, ELBOWS].T @ (differences.passive_damping * elbow[k]),
                                  rcond=None)[0]
        u[k] = np.linalg.lstsq(g, ydd - f, rcond=None)[0] + passive   # eq. 36 solved for u
    return u + differences.joint_damping * crank + differences.joint_friction * np.sign(crank), null


def needed_torque(params: SlideParameters, differences: PlantDifferences,
                  reference: ReferenceSamples) -> np.ndarray:
    """(N,) the smallest largest drive torque [N m] with which the robot ``params`` +
    ``differences`` follows ``reference`` exactly at each sample (module docstring).

    Examples
    --------
    >>> import numpy as np
    >>> from scenarios.definition.trajectory import STrajectory
    >>> tau = needed_torque(SlideParameters(), PlantDifferences(), STrajectory().sample(0.01))
    >>> bool(tau[0] == 0.0 and tau.max() > 0.0)       # at rest the horizontal robot needs none
    True
    """
    return least_largest(*drive_torques(params, differences, reference))
