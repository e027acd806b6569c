"""A circle (or an arc of one): ``revolutions`` turns about the centre, counter-clockwise if
positive, psi turning by ``psi_turn`` on the way; sin^2 speed ramps as the S's."""

from __future__ import annotations

import math
from dataclasses import dataclass, field

import numpy as np

from moving_slide.errors import BadInput
from scenarios.definition.trajectory.base import check_finite, check_positive
from scenarios.definition.trajectory.ramped import RampedTrajectory


@dataclass(frozen=True)
class CircleTrajectory(RampedTrajectory):
    """Circle of ``radius`` [m] about (centre_x, centre_y), from the angle ``start_deg``.

    Examples
    --------
    >>> c = CircleTrajectory(radius=0.02)
    >>> c.sample(0.01).y[0].round(4).tolist()   # starts at the start angle -90 deg
    [0.0, -0.02, 0.0]
    """

    centre_x: float = 0.0
    centre_y: float = 0.0
    radius: float = 0.02
    revolutions: float = 1.0     # turns about the centre, + counter-clockwise
    start_deg: float = -90.0     # polar angle of the first point
    psi_start: float = 0.0       # [rad]
    psi_turn: float = 0.0        # change of psi over the motion [rad]
    rest: float = 0.5            # [s] at rest before and after
    motion: float = 8.0          # [s]
    ramp: float = 1.0            # [s] each sin^2 speed ramp
    kind: str = field(default="circle", init=False)

    def __post_init__(self) -> None:
        check_positive("radius", self.radius, "m")
        for name in ("centre_x", "centre_y", "start_deg", "psi_start", "psi_turn"):
            check_finite(name, getattr(self, name))
        if not (math.isfinite(self.revolutions) and self.revolutions != 0.0):
            raise BadInput(f"revolutions = {self.revolutions!r}: must be finite and non-zero")
        self.check_timing()

    def evaluate(self, t: np.ndarray) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
        p, pd, pdd = self.progress(t)
        turn = 2 * math.pi * self.revolutions
        theta, w, wd = math.radians(self.start_deg) + turn * p, turn * pd, turn * pdd
        c, s, r = np.cos(theta), np.sin(theta), self.radius
        y = np.column_stack((self.centre_x + r * c, self.centre_y + r * s, self.psi_start + self.psi_turn * p))
        yd = np.column_stack((-r * s * w, r * c * w, self.psi_turn * pd))
        ydd = np.column_stack((-r * (c * w**2 + s * wd), r * (c * wd - s * w**2), self.psi_turn * pdd))
        return y, yd, ydd
