"""The torques a reference needs from the model: the minimum-norm drive torques that make
the nominal robot follow it exactly, u_k = pinv(g(y_k)) (y''_k - f(y_k, y'_k)) (eq. 36),
and the check of their peak against a limit, before any run."""

from __future__ import annotations

from functools import lru_cache
from typing import NamedTuple

import numpy as np

from robot import MovingSlide, SlideParameters
from scenarios.definition.trajectory.base import ReferenceSamples, Trajectory


class TorquePeak(NamedTuple):
    torque: float      # largest |u_i| along the reference [N m]
    drive: int         # its drive, 1..4
    t: float           # its time [s]
    pose: np.ndarray   # (3,) its pose


def feedforward_torques(params: SlideParameters, reference: ReferenceSamples) -> np.ndarray:
    """(N, 4) minimum-norm torques u = pinv(g) (y'' - f) along the reference (eq. 36)."""
    slide = MovingSlide(params)
    f, g = zip(*(slide.dynamics(y, yd) for y, yd in zip(reference.y, reference.yd)))
    return np.einsum("nij,nj->ni", np.linalg.pinv(np.array(g)), reference.ydd - np.array(f))


def peak_torque_estimate(params: SlideParameters, reference: ReferenceSamples) -> TorquePeak:
    """The largest feedforward torque along the reference, where and on which drive."""
    u = np.abs(feedforward_torques(params, reference))
    k, i = np.unravel_index(int(np.argmax(u)), u.shape)
    return TorquePeak(float(u[k, i]), int(i) + 1, float(reference.t[k]), reference.y[k].copy())


@lru_cache(maxsize=64)
def check_torque(trajectory: Trajectory, params: SlideParameters, Ts: float, limit: float,
                 limit_name: str) -> None:
    """ValueError, in one line, if the path needs more than ``limit`` N m on some drive."""
    peak = peak_torque_estimate(params, trajectory.sample(Ts))
    if peak.torque > limit:
        raise ValueError(f"{trajectory.kind} trajectory {trajectory.where(peak.t, peak.pose)}: needs "
                         f"{peak.torque:.3g} N m on drive {peak.drive} (model estimate pinv(g) "
                         f"(y'' - f)), allowed <= {limit_name} = {limit:g} N m")
