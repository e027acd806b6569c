"""Waypoints: straight segments between poses (x, y, psi), each followed with the
minimum-jerk (quintic) time law and a stop at every waypoint.

Velocity and acceleration vanish at each waypoint, so the reference is C2 across the joins
(only the jerk jumps there) and the torques stay finite. Each segment takes the shortest
time that keeps the speed |(x', y')| <= ``max_speed`` and |psi'| <= ``max_angular_speed``:
the quintic's peak rate is 15/8 of its mean, so T = 15/8 max(d / max_speed, |dpsi| /
max_angular_speed). The platform starts at the first point after ``rest`` seconds, may pause
``dwell`` seconds at each intermediate waypoint, and rests ``rest`` seconds at the last.
"""

from __future__ import annotations

from dataclasses import dataclass, field
from functools import cached_property

import numpy as np

from moving_slide.errors import BadInput
from scenarios.definition.trajectory.base import Trajectory, check_finite, check_non_negative, check_positive
from scenarios.definition.trajectory.timelaw import QUINTIC_PEAK_SPEED, quintic

Pose = tuple[float, float, float]


@dataclass(frozen=True)
class WaypointsTrajectory(Trajectory):
    """Stop-and-go motion through ``points`` [(m, m, rad), ...] within the speed limits.

    Examples
    --------
    >>> w = WaypointsTrajectory(points=((0.0, 0.0, 0.0), (0.02, 0.0, 0.1)), max_speed=0.02)
    >>> round(w.duration, 4)   # 0.5 s rest, 15/8 * 0.02 m / 0.02 m/s, 0.5 s rest
    2.875
    """

    points: tuple[Pose, ...] = ()
    max_speed: float = 0.02          # [m/s] of the platform centre
    max_angular_speed: float = 0.2   # [rad/s] of psi
    rest: float = 0.5                # [s] at rest before the first and after the last point
    dwell: float = 0.0               # [s] pause at each intermediate waypoint
    kind: str = field(default="waypoints", init=False)

    def __post_init__(self) -> None:
        if len(self.points) < 2:
            raise BadInput(f"points: must list at least 2 waypoints [x, y, psi], got {len(self.points)}")
        for i, point in enumerate(self.points):
            for axis, value in zip(("x", "y", "psi"), point):
                check_finite(f"points[{i}].{axis}", value)
        check_positive("max_speed", self.max_speed, "m/s")
        check_positive("max_angular_speed", self.max_angular_speed, "rad/s")
        check_non_negative("rest", self.rest, "s")
        check_non_negative("dwell", self.dwell, "s")
        for i, step in enumerate(np.diff(self.waypoints, axis=0)):
            if not np.any(step):
                raise BadInput(f"points[{i + 1}]: repeats points[{i}] = {list(self.points[i])}; "
                                 f"consecutive waypoints must differ")

    @cached_property
    def waypoints(self) -> np.ndarray:
        return np.array(self.points, dtype=float)

    @cached_property
    def segment_times(self) -> np.ndarray:
        """Duration of each segment [s]: the quintic's peak rate at the tighter limit."""
        step = np.diff(self.waypoints, axis=0)
        need = np.maximum(np.hypot(step[:, 0], step[:, 1]) / self.max_speed,
                          np.abs(step[:, 2]) / self.max_angular_speed)
        return QUINTIC_PEAK_SPEED * need

    @cached_property
    def starts(self) -> np.ndarray:
        """Departure time from each waypoint but the last [s]."""
        spans = self.segment_times + self.dwell
        return self.rest + np.concatenate(([0.0], np.cumsum(spans[:-1])))

    @property
    def duration(self) -> float:
        return float(self.starts[-1] + self.segment_times[-1] + self.rest)

    def evaluate(self, t: np.ndarray) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
        t = np.asarray(t, dtype=float)
        index = np.clip(np.searchsorted(self.starts, t, side="right") - 1, 0, len(self.starts) - 1)
        T = self.segment_times[index]
        p, pd, pdd = quintic((t - self.starts[index]) / T)
        start, step = self.waypoints[index], np.diff(self.waypoints, axis=0)[index]
        return (start + p[:, None] * step, (pd / T)[:, None] * step, (pdd / T**2)[:, None] * step)

    @cached_property
    def marks(self) -> tuple[tuple[float, str], ...]:
        """Each departure ('waypoint i -> i+1'), each arrival when the platform dwells there
        ('at waypoint i'), and the final 'stop' (waypoints numbered from 1)."""
        marks: list[tuple[float, str]] = []
        for i, start in enumerate(self.starts):
            if i and self.dwell > 0.0:
                marks.append((float(start - self.dwell), f"at waypoint {i + 1}"))
            marks.append((float(start), f"waypoint {i + 1} -> {i + 2}"))
        marks.append((float(self.starts[-1] + self.segment_times[-1]), "stop"))
        return tuple(marks)

    def path(self, points: int = 400) -> np.ndarray:
        """(n, 2) the straight segments through the waypoints' positions (``points`` unused:
        the corners are the whole path)."""
        return self.waypoints[:, :2].copy()

