"""Kinematics of the 4-RRR pinwheel: platform pose y = (x, y, psi) -> joint angles.

Joint vector q (11,) = (x, y, psi, theta1_0, theta2_0, ..., theta1_3, theta2_3): platform
pose, then per chain the absolute crank angle theta1 and the elbow angle theta2 (distal link
relative to the crank). The per-pose work is scalar (the model evaluates one pose per control
step, where Python's math beats numpy on 4-element arrays); batch functions loop over poses.
"""

from __future__ import annotations

import math
from typing import NamedTuple

import numpy as np
from scipy.linalg import lapack

from moving_slide.errors import BadInput, SingularMatrixError, StateError
from robot.parameters import N_CHAINS, SlideParameters

NQ = 3 + 2 * N_CHAINS
CRANKS = np.arange(3, NQ, 2)      # indices of the actuated crank angles in q
ELBOWS = CRANKS + 1


class Chain(NamedTuple):
    """Inverse kinematics of one chain at one pose (elbow branch of the home pose)."""

    theta1: float          # crank angle
    theta2: float          # elbow angle, in (-pi, 0)
    sin2: float            # sin(theta2) < 0: zero at a serial singularity
    cos2: float
    u1: tuple[float, float]    # unit vector along the crank
    u2: tuple[float, float]    # unit vector along the distal link
    arm: tuple[float, float]   # platform centre -> pin, world frame
    pin: tuple[float, float]   # pin position, world frame

    def rows(self, l1: float, l2: float) -> tuple[tuple[float, ...], tuple[float, ...]]:
        """Rows of S for theta1 and phi = theta1 + theta2 (q' = S y').

        Pin velocity p' = (x' - psi' arm_y, y' + psi' arm_x); inverting the 2-link Jacobian,
        theta1' = u2 . p' / (L1 sin theta2) and phi' = -u1 . p' / (L2 sin theta2).
        """
        (c1, s1), (c2, s2), (ax, ay) = self.u1, self.u2, self.arm
        k1, k2 = 1.0 / (l1 * self.sin2), -1.0 / (l2 * self.sin2)
        return ((k1 * c2, k1 * s2, k1 * (ax * s2 - ay * c2)),
                (k2 * c1, k2 * s1, k2 * (ax * s1 - ay * c1)))


class Kinematics:
    """Inverse kinematics, joint velocities and singularity margin of the pinwheel."""

    def __init__(self, params: SlideParameters) -> None:
        self.params = params
        self.l1, self.l2 = params.crank_length, params.distal_length
        self.bases = tuple(params.base(i) for i in range(N_CHAINS))
        self.pins = tuple(params.pin(i) for i in range(N_CHAINS))
        self._k = ((self.l1**2 + self.l2**2), 2 * self.l1 * self.l2)

    def solve(self, x: float, y: float, psi: float) -> tuple[Chain, ...]:
        """Analytic 2-link inverse kinematics of every chain; StateError if out of reach."""
        l1, l2 = self.l1, self.l2
        c, s = math.cos(psi), math.sin(psi)
        chains = []
        for (bx, by), (px, py) in zip(self.bases, self.pins):
            ax, ay = c * px - s * py, s * px + c * py
            dx, dy = x + ax - bx, y + ay - by
            cos2 = (dx * dx + dy * dy - self._k[0]) / self._k[1]
            if not abs(cos2) < 1.0:
                raise StateError(f"pose y = {_fmt((x, y, psi))} is out of reach: a chain would need "
                                 f"|cos(theta2)| = {abs(cos2):.4f}, allowed < 1")
            sin2 = -math.sqrt(1.0 - cos2 * cos2)
            theta1 = math.atan2(dy, dx) - math.atan2(l2 * sin2, l1 + l2 * cos2)
            phi = theta1 + math.atan2(sin2, cos2)
            chains.append(Chain(theta1, phi - theta1, sin2, cos2, (math.cos(theta1), math.sin(theta1)),
                                (math.cos(phi), math.sin(phi)), (ax, ay), (x + ax, y + ay)))
        return tuple(chains)

    def margin(self, chains: tuple[Chain, ...]) -> float:
        """Distance to singularity in [0, 1], 1 at home: the smaller of min_i |sin theta2_i|
        (serial) and sigma_min(W) / sqrt(2) (parallel), W (4 x 3) the unit wrenches of the
        distal links on the platform [u2_i, (arm_i x u2_i) / pin_radius]."""
        r = self.params.pin_radius
        w = np.array([(ch.u2[0], ch.u2[1], (ch.arm[0] * ch.u2[1] - ch.arm[1] * ch.u2[0]) / r) for ch in chains])
        _, singular_values, _, info = lapack.dgesdd(w, compute_uv=0)   # numpy's svd costs 6 us, this 2.5
        if info != 0:
            raise SingularMatrixError(f"SVD of the distal-link wrench matrix did not converge (info={info})")
        sigma = singular_values[-1]
        return min(min(abs(ch.sin2) for ch in chains), sigma / math.sqrt(2.0))

    def checked(self, pose: np.ndarray) -> tuple[Chain, ...]:
        """Chains at one pose; StateError if out of reach or closer to a singularity than allowed."""
        chains = self.solve(*pose)
        m = self.margin(chains)
        if m < self.params.min_margin:
            raise StateError(f"pose y = {_fmt(pose)} is too close to a singularity: margin "
                             f"{m:.3f}, allowed >= {self.params.min_margin}")
        return chains

    def _each(self, y: np.ndarray, name: str, fn) -> np.ndarray:
        """Apply fn(pose) to one pose (3,) or each of a batch (N, 3)."""
        y = as_poses(y, name)
        if y.ndim == 1:
            return np.asarray(fn(y))
        return np.array([fn(pose) for pose in y])

    def inverse_kinematics(self, y: np.ndarray) -> np.ndarray:
        """Joint vector q (11,) or (N, 11) for platform pose(s) y."""
        def one(pose):
            chains = self.checked(pose)
            return [*pose] + [a for ch in chains for a in (ch.theta1, ch.theta2)]
        return self._each(y, "y", one)

    def jacobian(self, y: np.ndarray) -> np.ndarray:
        """S (11, 3) or (N, 11, 3) with q' = S(y) y' (the loops closed per chain)."""
        return self._each(y, "y", lambda pose: jacobian_from(self.solve(*pose), self.l1, self.l2))

    def joint_velocities(self, y: np.ndarray, yd: np.ndarray) -> np.ndarray:
        """q' (11,) or (N, 11) = S(y) y' for platform velocity yd of y's shape."""
        y, yd = as_poses(y, "y"), as_poses(yd, "yd")
        if yd.shape != y.shape:
            raise BadInput(f"yd has shape {yd.shape}, expected {y.shape} like y")
        s = self._each(y, "y", lambda pose: jacobian_from(self.checked(pose), self.l1, self.l2))
        return np.einsum("...ij,...j->...i", s, yd)

    def singularity_margin(self, y: np.ndarray) -> np.ndarray | float:
        """Margin in [0, 1] (1 at home) at pose(s) y; ValueError if out of reach."""
        m = self._each(y, "y", lambda pose: self.margin(self.solve(*pose)))
        return float(m) if m.ndim == 0 else m

    def link_points(self, y: np.ndarray) -> np.ndarray:
        """(4, 3, 2) or (N, 4, 3, 2) points [base, elbow, pin] of each chain; pins are the platform's."""
        def one(pose):
            return [(base, (base[0] + self.l1 * ch.u1[0], base[1] + self.l1 * ch.u1[1]), ch.pin)
                    for base, ch in zip(self.bases, self.checked(pose))]
        return self._each(y, "y", one)


def jacobian_from(chains: tuple[Chain, ...], l1: float, l2: float) -> np.ndarray:
    """S (11, 3): identity for the platform, then per chain the theta1 and theta2 rows."""
    rows = [(1.0, 0.0, 0.0), (0.0, 1.0, 0.0), (0.0, 0.0, 1.0)]
    for ch in chains:
        r1, rphi = ch.rows(l1, l2)
        rows += [r1, (rphi[0] - r1[0], rphi[1] - r1[1], rphi[2] - r1[2])]
    return np.array(rows)


def as_poses(a: np.ndarray, name: str) -> np.ndarray:
    """Float array of shape (3,) or (N, 3); ValueError naming the argument otherwise."""
    return as_array(a, name, (3,), (-1, 3))


def as_array(a: np.ndarray, name: str, *shapes: tuple[int, ...]) -> np.ndarray:
    """Finite float array of one of ``shapes`` (-1: any length); BadInput naming ``name`` for a
    wrong shape, StateError for a NaN or inf."""
    a = np.asarray(a, dtype=float)
    if a.shape not in shapes and not any(
            a.ndim == len(sh) and all(n in (-1, m) for n, m in zip(sh, a.shape)) for sh in shapes):
        wanted = " or ".join(str(sh).replace("-1", "N") for sh in shapes)
        raise BadInput(f"{name} has shape {a.shape}, expected {wanted}")
    if not all_finite(a):
        raise StateError(f"{name} = {a} contains NaN or inf")
    return a


def all_finite(a: np.ndarray) -> bool:
    """Whether every entry of the float array ``a`` is finite: a finite sum of squares says so
    in one cheap call (the per-step checks see small arrays); an overflow looks entry by entry."""
    flat = a.ravel()
    return math.isfinite(flat @ flat) or bool(np.isfinite(a).all())


def _fmt(y) -> str:
    return np.array2string(np.asarray(y, dtype=float), precision=4, separator=", ")
