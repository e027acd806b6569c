"""Shared by the kinds that move along their path with the S's sin^2 speed ramps (s, circle,
line): at rest for ``rest`` seconds, in motion for ``motion`` seconds with a ramp of
``ramp`` seconds at each end (so the acceleration is continuous), at rest again."""

from __future__ import annotations

import numpy as np

from moving_slide.errors import BadInput
from scenarios.definition.trajectory.base import Trajectory, check_non_negative, check_positive
from scenarios.definition.trajectory.timelaw import ramp_progress


class RampedTrajectory(Trajectory):
    """A trajectory timed by ``rest``, ``motion`` and ``ramp`` (fields of the dataclass)."""

    motion: float
    ramp: float

    def check_timing(self) -> None:
        check_non_negative("rest", self.rest, "s")
        check_positive("motion", self.motion, "s")
        check_positive("ramp", self.ramp, "s")
        if not self.ramp <= self.motion / 2:
            raise BadInput(f"ramp = {self.ramp!r}: must lie in (0, motion / 2 = {self.motion / 2}] s")

    @property
    def duration(self) -> float:
        return 2 * self.rest + self.motion

    def progress(self, t: np.ndarray) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
        """p(t), p'(t), p''(t) from p = 0 before the motion to p = 1 after it."""
        return ramp_progress(np.asarray(t, dtype=float), self.rest, self.motion, self.ramp, 1.0)

    @property
    def marks(self) -> tuple[tuple[float, str], ...]:
        """The motion's start (labelled with the kind) and its stop."""
        return ((self.rest, self.kind), (self.rest + self.motion, "stop"))
