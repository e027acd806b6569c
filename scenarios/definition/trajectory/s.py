"""The 'S' test trajectory of Fig. 2 (right), dimensioned by us (ERRATA 9).

Straight segments ("abscissae") and circular arcs: line -> arc (lower bowl) -> arc (upper
bowl) -> line, point-symmetric about ``centre`` and turned by ``tilt_deg``. The platform rests
for ``rest`` seconds, moves along the path with a smooth speed profile (sin^2 ramps, so the
acceleration is continuous and bounded), and rests again. The yaw reference psi stays 0
(the other kinds may turn it).

Default size and tilt: the averaged model's psi-row coupling terms (A[2,3], A[2,4], A[5,3],
A[5,4] of eq. 39) come from N = 1/2 df/dy' ~ (-11.5 / m) * mean(y') at the centre, so they need
the S's net displacement to point along (-0.11, 1) and be ~0.1-0.3 m; a larger S, though,
spreads g (eq. 40) beyond 5 %. Radius 35 mm, lines 30 mm, tilt 40 deg give the paper's signs,
A-coupling ratios 0.6-1.6 and B within 3 %, at a singularity margin >= 0.85.
"""

from __future__ import annotations

import math
from dataclasses import dataclass, field
from functools import cached_property

import numpy as np

from scenarios.definition.trajectory.base import check_finite, check_positive
from scenarios.definition.trajectory.ramped import RampedTrajectory
from scenarios.definition.trajectory.timelaw import ramp_progress, ramp_time_at


@dataclass(frozen=True)
class Segment:
    label: str
    start: np.ndarray      # (2,) start point
    heading: float         # heading at the start [rad]
    length: float          # [m]
    curvature: float       # [1/m], + turns left (CCW), 0 for a line

    def at(self, s: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
        """Points (n, 2) and unit tangents (n, 2) at arc lengths s (n,) from the start."""
        h = self.heading + self.curvature * s
        tangent = np.stack((np.cos(h), np.sin(h)), axis=-1)
        if self.curvature == 0.0:
            return self.start + s[:, None] * tangent, tangent
        k, h0 = self.curvature, self.heading
        offset = np.stack((np.sin(h) - math.sin(h0), math.cos(h0) - np.cos(h)), axis=-1) / k
        return self.start + offset, tangent


@dataclass(frozen=True)
class STrajectory(RampedTrajectory):
    """Settings of the S [m, s, deg]; the default takes ~9 s and stays far from singularities.

    Examples
    --------
    >>> STrajectory().sample(0.01).y.shape
    (901, 3)
    """

    centre_x: float = 0.0
    centre_y: float = 0.0
    radius: float = 0.035       # both arcs
    line_length: float = 0.03   # both straight segments
    tilt_deg: float = 40.0      # turn of the whole S about its centre
    rest: float = 0.5           # at rest before and after the motion
    motion: float = 8.0         # duration of the motion along the path
    ramp: float = 1.0           # duration of each sin^2 speed ramp (start, stop)
    kind: str = field(default="s", init=False)

    def __post_init__(self) -> None:
        for name in ("radius", "line_length"):
            check_positive(name, getattr(self, name))
        self.check_timing()
        for name in ("centre_x", "centre_y", "tilt_deg"):
            check_finite(name, getattr(self, name))
        # reach and singularity margin depend on the robot: the scenario checks them with its own

    @cached_property
    def segments(self) -> tuple[Segment, ...]:
        r, l, tilt = self.radius, self.line_length, math.radians(self.tilt_deg)
        c, s = math.cos(tilt), math.sin(tilt)
        turn = np.array([[c, -s], [s, c]])
        centre = np.array([self.centre_x, self.centre_y])
        plan = (("line 1", (-l, -2 * r), 0.0, l, 0.0),
                ("arc 1", (0.0, -2 * r), 0.0, math.pi * r, 1 / r),
                ("arc 2", (0.0, 0.0), math.pi, math.pi * r, -1 / r),
                ("line 2", (0.0, 2 * r), 0.0, l, 0.0))
        return tuple(Segment(label, centre + turn @ np.array(p), h + tilt, length, k)
                     for label, p, h, length, k in plan)

    @property
    def length(self) -> float:
        return sum(seg.length for seg in self.segments)

    def _progress(self, t: np.ndarray) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
        """Arc length s(t), speed s'(t), s''(t): sin^2 ramps up and down, cruise between."""
        return ramp_progress(t, self.rest, self.motion, self.ramp, self.length)

    def _along(self, s: np.ndarray) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
        """Points, tangents and curvatures at path lengths s."""
        ends = np.cumsum([seg.length for seg in self.segments])
        index = np.minimum(np.searchsorted(ends, s, side="right"), len(self.segments) - 1)
        p, tangent, kappa = np.empty((s.size, 2)), np.empty((s.size, 2)), np.empty(s.size)
        for i, seg in enumerate(self.segments):
            sel = index == i
            p[sel], tangent[sel] = seg.at(s[sel] - (ends[i] - seg.length))
            kappa[sel] = seg.curvature
        return p, tangent, kappa

    def evaluate(self, t: np.ndarray) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
        s, sd, sdd = self._progress(t)
        p, tangent, kappa = self._along(s)
        normal = np.stack((-tangent[:, 1], tangent[:, 0]), axis=-1)
        y, yd, ydd = (np.zeros((t.size, 3)) for _ in range(3))
        y[:, :2] = p
        yd[:, :2] = sd[:, None] * tangent
        ydd[:, :2] = sdd[:, None] * tangent + (sd**2 * kappa)[:, None] * normal   # s'' T + s'^2 kappa n
        return y, yd, ydd

    @cached_property
    def marks(self) -> tuple[tuple[float, str], ...]:
        """Times at which each segment starts, and the final stop."""
        ends = np.concatenate(([0.0], np.cumsum([seg.length for seg in self.segments])))
        times = self._time_at(ends)
        labels = [seg.label for seg in self.segments] + ["stop"]
        return tuple((float(tm), label) for tm, label in zip(times, labels))

    def _time_at(self, s: np.ndarray) -> np.ndarray:
        """Times at which the path length reaches s (s(t) increases during the motion)."""
        return ramp_time_at(s, self.rest, self.motion, self.ramp, self.length)

    def path(self, points: int = 400) -> np.ndarray:
        """(points, 2) the drawn path."""
        return self._along(np.linspace(0.0, self.length, points))[0]
