"""The 'S' test trajectory of Fig. 2 (right), dimensioned by us (ERRATA 9).

Straight segments ("abscissae") and circular arcs: line -> arc (lower bowl) -> arc (upper
bowl) -> line, point-symmetric about ``centre`` and turned by ``tilt_deg``. The platform rests
for ``rest`` seconds, moves along the path with a smooth speed profile (sin^2 ramps, so the
acceleration is continuous and bounded), and rests again. The yaw reference psi stays 0.

Default size and tilt: the averaged model's psi-row coupling terms (A[2,3], A[2,4], A[5,3],
A[5,4] of eq. 39) come from N = 1/2 df/dy' ~ (-11.5 / m) * mean(y') at the centre, so they need
the S's net displacement to point along (-0.11, 1) and be ~0.1-0.3 m; a larger S, though,
spreads g (eq. 40) beyond 5 %. Radius 35 mm, lines 30 mm, tilt 40 deg give the paper's signs,
A-coupling ratios 0.6-1.6 and B within 3 %, at a singularity margin >= 0.85.
"""

from __future__ import annotations

import math
from dataclasses import dataclass
from functools import cached_property

import numpy as np

from robot.kinematics import Kinematics
from robot.parameters import SlideParameters


@dataclass(frozen=True)
class ReferenceSamples:
    """Reference at t_k = k Ts: pose, velocity, acceleration; segment marks; drawn path."""

    t: np.ndarray                         # (N,)
    y: np.ndarray                         # (N, 3) pose (x, y, psi)
    yd: np.ndarray                        # (N, 3)
    ydd: np.ndarray                       # (N, 3)
    marks: tuple[tuple[float, str], ...]  # (time, label of the segment that starts)
    path: np.ndarray                      # (M, 2) the drawn path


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
class STrajectory:
    """Settings of the S [m, s, deg]; the default takes ~9 s and stays far from singularities."""

    centre_x: float = 0.0
    centre_y: float = 0.0
    radius: float = 0.035       # both arcs
    line_length: float = 0.03   # both straight segments
    tilt_deg: float = 40.0      # turn of the whole S about its centre
    rest: float = 0.5           # at rest before and after the motion
    motion: float = 8.0         # duration of the motion along the path
    ramp: float = 1.0           # duration of each sin^2 speed ramp (start, stop)

    def __post_init__(self) -> None:
        for name in ("radius", "line_length", "motion", "ramp"):
            _positive(name, getattr(self, name))
        if not (math.isfinite(self.rest) and self.rest >= 0.0):
            raise ValueError(f"rest = {self.rest!r}: must lie in [0, inf) s")
        if not self.ramp <= self.motion / 2:
            raise ValueError(f"ramp = {self.ramp!r}: must lie in (0, motion / 2 = {self.motion / 2}] s")
        for name in ("centre_x", "centre_y", "tilt_deg"):
            if not math.isfinite(getattr(self, name)):
                raise ValueError(f"{name} = {getattr(self, name)!r}: must be finite")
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
    def duration(self) -> float:
        return 2 * self.rest + self.motion

    @property
    def length(self) -> float:
        return sum(seg.length for seg in self.segments)

    def _progress(self, t: np.ndarray) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
        """Arc length s(t), speed s'(t), s''(t): sin^2 ramps up and down, cruise between."""
        vmax = self.length / (self.motion - self.ramp)   # the two ramps together lose one ramp
        tau = np.clip(t - self.rest, 0.0, self.motion)
        w = math.pi / (2 * self.ramp)
        up, down = np.minimum(tau, self.ramp), np.clip(tau - (self.motion - self.ramp), 0.0, self.ramp)
        # int_0^a sin^2(w t) dt = a/2 - sin(2 w a)/(4 w)
        s = vmax * (up / 2 - np.sin(2 * w * up) / (4 * w)
                    + np.clip(tau - self.ramp, 0.0, self.motion - 2 * self.ramp)
                    + down / 2 + np.sin(2 * w * down) / (4 * w))
        ramp_up = tau < self.ramp
        ramp_down = tau > self.motion - self.ramp
        sd = vmax * np.where(ramp_up, np.sin(w * up) ** 2, np.where(ramp_down, np.cos(w * down) ** 2, 1.0))
        sdd = vmax * w * np.where(ramp_up, np.sin(2 * w * up), np.where(ramp_down, -np.sin(2 * w * down), 0.0))
        moving = (t > self.rest) & (t < self.rest + self.motion)
        return s, sd * moving, sdd * moving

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

    def sample(self, Ts: float) -> ReferenceSamples:
        """Reference at t_k = k Ts, k = 0 .. duration / Ts."""
        if not (math.isfinite(Ts) and 0.0 < Ts <= self.duration / 10):
            raise ValueError(f"Ts = {Ts!r}: must lie in (0, {self.duration / 10}] s")
        t = np.arange(int(math.floor(self.duration / Ts + 1e-9)) + 1) * Ts
        s, sd, sdd = self._progress(t)
        p, tangent, kappa = self._along(s)
        normal = np.stack((-tangent[:, 1], tangent[:, 0]), axis=-1)
        y, yd, ydd = (np.zeros((t.size, 3)) for _ in range(3))
        y[:, :2] = p
        yd[:, :2] = sd[:, None] * tangent
        ydd[:, :2] = sdd[:, None] * tangent + (sd**2 * kappa)[:, None] * normal   # s'' T + s'^2 kappa n
        return ReferenceSamples(t, y, yd, ydd, self.marks, self.path())

    @property
    def marks(self) -> tuple[tuple[float, str], ...]:
        """Times at which each segment starts, and the final stop."""
        ends = np.concatenate(([0.0], np.cumsum([seg.length for seg in self.segments])))
        times = self._time_at(ends)
        labels = [seg.label for seg in self.segments] + ["stop"]
        return tuple((float(tm), label) for tm, label in zip(times, labels))

    def _time_at(self, s: np.ndarray) -> np.ndarray:
        """Times at which the path length reaches s (s(t) increases during the motion)."""
        fine = self.rest + np.linspace(0.0, self.motion, 200001)
        progress = self._progress(fine)[0]
        times = np.interp(s, progress, fine)
        times[0], times[-1] = self.rest, self.rest + self.motion
        return times

    def path(self, points: int = 400) -> np.ndarray:
        """(points, 2) the drawn path."""
        return self._along(np.linspace(0.0, self.length, points))[0]

    def check_reach(self, params: SlideParameters) -> None:
        """ValueError naming the first segment that leaves reach or the singularity margin."""
        kin = Kinematics(params)
        for seg in self.segments:
            p, _ = seg.at(np.linspace(0.0, seg.length, 101))
            poses = np.column_stack((p, np.zeros(len(p))))
            try:
                margin = kin.singularity_margin(poses)
            except ValueError as error:
                raise ValueError(f"S trajectory segment '{seg.label}': {error}") from None
            if np.min(margin) < params.min_margin:
                k = int(np.argmin(margin))
                raise ValueError(f"S trajectory segment '{seg.label}' passes {np.round(p[k], 4)} "
                                 f"with singularity margin {margin[k]:.3f}, allowed >= {params.min_margin}")


def _positive(name: str, value: float) -> None:
    if not (math.isfinite(value) and value > 0.0):
        raise ValueError(f"{name} = {value!r}: must lie in (0, inf)")
