"""The reference motions a scenario can follow, chosen by ``[trajectory] kind``.

A kind is a module holding one frozen dataclass (a ``Trajectory``) and one line in KINDS.
Every kind is C2 and rest-to-rest, may turn psi (except the S, whose psi stays 0), and
samples itself at Ts into a ``ReferenceSamples``.
"""

from __future__ import annotations

from pathlib import Path
from typing import Any

from moving_slide.errors import BadInput
from scenarios.definition.tables import did_you_mean
from scenarios.definition.trajectory.base import ReferenceSamples, Trajectory
from scenarios.definition.trajectory.circle import CircleTrajectory
from scenarios.definition.trajectory.csvfile import CsvTrajectory
from scenarios.definition.trajectory.line import LineTrajectory
from scenarios.definition.trajectory.s import STrajectory
from scenarios.definition.trajectory.waypoints import WaypointsTrajectory

KINDS: dict[str, type[Trajectory]] = {
    "s": STrajectory,
    "waypoints": WaypointsTrajectory,
    "csv": CsvTrajectory,
    "circle": CircleTrajectory,
    "line": LineTrajectory,
}

__all__ = ["KINDS", "CircleTrajectory", "CsvTrajectory", "LineTrajectory", "ReferenceSamples",
           "STrajectory", "Trajectory", "WaypointsTrajectory", "trajectory_from_table"]


def trajectory_from_table(table: dict[str, Any], where: str, folder: Path) -> Trajectory:
    """The trajectory of a ``[trajectory]`` table: ``kind`` (default 's') picks the class.

    Examples
    --------
    >>> t = trajectory_from_table({"kind": "line", "end": [0.02, 0.0, 0.1]}, "trajectory", Path("."))
    >>> type(t).__name__, t.duration
    ('LineTrajectory', 5.0)
    """
    table = dict(table)
    kind = table.pop("kind", "s")
    if not isinstance(kind, str) or kind not in KINDS:
        raise BadInput(f"{where}.kind: unknown kind {kind!r}{did_you_mean(str(kind), KINDS)}; "
                         f"allowed: {', '.join(KINDS)}")
    return KINDS[kind].from_table(table, where, folder)
