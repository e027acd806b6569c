"""A straight line from pose ``start`` to pose ``end`` (x, y, psi), with sin^2 speed ramps as
the S's."""

from __future__ import annotations

from dataclasses import dataclass, field

import numpy as np

from moving_slide.errors import BadInput
from scenarios.definition.trajectory.base import check_finite
from scenarios.definition.trajectory.ramped import RampedTrajectory

Pose = tuple[float, float, float]


@dataclass(frozen=True)
class LineTrajectory(RampedTrajectory):
    """Line between two poses [m, m, rad].

    Examples
    --------
    >>> LineTrajectory(end=(0.03, 0.0, 0.1)).sample(0.01).y[-1].round(4).tolist()
    [0.03, 0.0, 0.1]
    """

    start: Pose = (0.0, 0.0, 0.0)
    end: Pose = (0.03, 0.0, 0.0)
    rest: float = 0.5            # [s] at rest before and after
    motion: float = 4.0          # [s]
    ramp: float = 1.0            # [s] each sin^2 speed ramp
    kind: str = field(default="line", init=False)

    def __post_init__(self) -> None:
        for name in ("start", "end"):
            for axis, value in zip(("x", "y", "psi"), getattr(self, name)):
                check_finite(f"{name}.{axis}", value)
        if tuple(self.start) == tuple(self.end):
            raise BadInput(f"end = {list(self.end)}: must differ from start")
        self.check_timing()

    def evaluate(self, t: np.ndarray) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
        p, pd, pdd = self.progress(t)
        a, step = np.array(self.start), np.subtract(self.end, self.start)
        return a + p[:, None] * step, pd[:, None] * step, pdd[:, None] * step
