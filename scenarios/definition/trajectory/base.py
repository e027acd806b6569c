"""What every trajectory kind is: a rest-to-rest pose reference y(t) = (x, y, psi) that is
twice continuously differentiable (so the torques it needs stay finite), with its segment
marks, sampled at the control period, and checked along its whole length against a robot.

A kind implements ``duration``, ``evaluate`` (y, y', y'' at any times), ``marks`` and, if its
drawn path is not the sampled one, ``path``; the rest is shared here.
"""

from __future__ import annotations

import math
from abc import ABC, abstractmethod
from dataclasses import dataclass
from functools import lru_cache
from pathlib import Path
from typing import Any, Self

import numpy as np

from moving_slide.errors import BadInput
from robot.kinematics import Kinematics
from robot.parameters import SlideParameters
from scenarios.definition.tables import from_table

CHECK_STEP_S = 0.01     # time step of the reach checks along the path [s] ...
CHECK_POINTS_MAX = 20001  # ... at most this many poses (evenly spaced on traversals > 200 s)


@dataclass(frozen=True)
class ReferenceSamples:
    """Reference at t_k = k Ts: pose, velocity, acceleration; segment marks; drawn path;
    the events the metrics need: the segment changes and the noise windows [s]."""

    t: np.ndarray                         # (N,)
    y: np.ndarray                         # (N, 3) pose (x, y, psi)
    yd: np.ndarray                        # (N, 3)
    ydd: np.ndarray                       # (N, 3)
    marks: tuple[tuple[float, str], ...]  # (time, label of the segment that starts)
    path: np.ndarray                      # (M, 2) the drawn path
    changes: tuple[float, ...] = ()       # times the path's shape changes while it is followed
    noise_windows: tuple[tuple[float, float], ...] = ()  # amplified noise (set per run)


class Trajectory(ABC):
    """Interface of a trajectory kind (a frozen dataclass with a ``kind`` and a ``rest``)."""

    kind: str
    rest: float

    @property
    @abstractmethod
    def duration(self) -> float:
        """Whole traversal, rests included [s]."""

    @abstractmethod
    def evaluate(self, t: np.ndarray) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
        """Pose, velocity and acceleration (each (n, 3)) at times t (n,) in [0, duration]."""

    @property
    @abstractmethod
    def marks(self) -> tuple[tuple[float, str], ...]:
        """(time, label) at which each segment starts, the last one 'stop'."""

    @property
    def changes(self) -> tuple[float, ...]:
        """Segment changes the metrics look at: the marks between the start and the stop."""
        return tuple(t for t, _ in self.marks[1:-1])

    def path(self, points: int = 400) -> np.ndarray:
        """(points, 2) the drawn path: the positions at evenly spaced times of the motion."""
        start, stop = self.marks[0][0], self.marks[-1][0]
        return self.evaluate(np.linspace(start, stop, points))[0][:, :2]

    def check_period(self, Ts: float) -> None:
        """ValueError unless Ts can sample this trajectory (here: at least ten samples)."""
        if not (math.isfinite(Ts) and 0.0 < Ts <= self.duration / 10):
            raise BadInput(f"Ts = {Ts!r}: must lie in (0, {self.duration / 10:g}] s "
                             f"(a tenth of the trajectory)")

    def sample(self, Ts: float) -> ReferenceSamples:
        """Reference at t_k = k Ts, k = 0 .. duration / Ts."""
        self.check_period(Ts)
        t = np.arange(int(math.floor(self.duration / Ts + 1e-9)) + 1) * Ts
        y, yd, ydd = self.evaluate(t)
        return ReferenceSamples(t, y, yd, ydd, self.marks, self.path(), self.changes)

    def segment_at(self, t: float) -> str:
        """Label of the segment followed at time t (the first one during the initial rest)."""
        label = self.marks[0][1]
        for time, name in self.marks:
            if time <= t:
                label = name
        return label

    def where(self, t: float, pose: np.ndarray) -> str:
        """'at t = ... s (segment ...), pose (x, y, psi) = (...)' for error messages."""
        x, y, psi = (float(v) for v in pose)
        return (f"at t = {t:.3f} s (segment '{self.segment_at(t)}'), pose (x, y, psi) = "
                f"({x:.4f} m, {y:.4f} m, {psi:.4f} rad)")

    def check_reach(self, params: SlideParameters) -> None:
        """ValueError, in one line, at the first time the path leaves the robot's reach or its
        singularity margin (checked every CHECK_STEP_S along the whole traversal, at most at
        CHECK_POINTS_MAX times)."""
        _check_reach(self, params)

    @classmethod
    def from_table(cls, table: dict[str, Any], where: str, folder: Path) -> Self:
        """The kind from its TOML table (without ``kind``); ``folder`` holds the scenario file."""
        return from_table(cls, table, where)


@lru_cache(maxsize=64)
def _check_reach(trajectory: Trajectory, params: SlideParameters) -> None:
    """The first pose out of reach, else the pose of least margin if it is below the robot's."""
    kin = Kinematics(params)
    points = min(max(2, math.ceil(trajectory.duration / CHECK_STEP_S) + 1), CHECK_POINTS_MAX)
    t = np.linspace(0.0, trajectory.duration, points)
    poses = trajectory.evaluate(t)[0]
    margins = np.empty(t.size)
    for k, pose in enumerate(poses):
        try:
            margins[k] = kin.margin(kin.solve(*pose))
        except ValueError as error:
            raise BadInput(f"{trajectory.kind} trajectory {trajectory.where(t[k], pose)}: {error}") from None
    k = int(np.argmin(margins))
    if margins[k] < params.min_margin:
        raise BadInput(f"{trajectory.kind} trajectory {trajectory.where(t[k], poses[k])}: singularity "
                         f"margin {margins[k]:.3f}, allowed >= {params.min_margin}")


def check_non_negative(name: str, value: float, unit: str = "") -> None:
    if not (math.isfinite(value) and value >= 0.0):
        raise BadInput(f"{name} = {value!r}: must lie in [0, inf) {unit}".rstrip())


def check_positive(name: str, value: float, unit: str = "") -> None:
    if not (math.isfinite(value) and value > 0.0):
        raise BadInput(f"{name} = {value!r}: must lie in (0, inf) {unit}".rstrip())


def check_finite(name: str, value: float) -> None:
    if not math.isfinite(value):
        raise BadInput(f"{name} = {value!r}: must be finite")
