"""What one closed-loop run produced: the data contract between the stepping loop, the
metrics, the claims and the Rerun recording.

Arrays have one row per control step k (time t_k = k Ts). Rows that were not reached
(a run that diverged or was interrupted) are not present: every array has ``steps`` rows.
"""

from __future__ import annotations

import math
from dataclasses import dataclass, field

import numpy as np


@dataclass
class RunLog:
    scenario: str
    controller: str
    seed: int
    Ts: float
    t: np.ndarray                 # (N,) time of step k [s]
    reference: np.ndarray         # (N, 3) reference pose r_k = (x, y, psi)
    y: np.ndarray                 # (N, 3) true platform pose from MuJoCo at t_k
    yd: np.ndarray                # (N, 3) true platform velocity at t_k
    measured: np.ndarray          # (N, 6) state the controller saw (sensed state + measurement noise)
    u: np.ndarray                 # (N, 4) drive torques commanded for [t_k, t_k + Ts) [N m]
    applied: np.ndarray           # (N, 4) torques the drives applied (after their limits) [N m]; nan: not stepped
    loop_violation: np.ndarray    # (N,) loop-closure violation after the step [m]
    disturbances: dict[str, np.ndarray] = field(default_factory=dict)  # active stream -> (N, channels), own units
    disturbance_labels: dict[str, tuple[str, ...]] = field(default_factory=dict)  # "x [m]" per channel
    process_wrench: np.ndarray | None = None  # (N, 2, 3) wrench pulse pair realising B_xw w_k [N, N m]
    marks: tuple[tuple[float, str], ...] = ()          # segment starts and the stop (time, label)
    noise_windows: tuple[tuple[float, float], ...] = ()  # (start, end) of amplified disturbance [s]
    status: str = "completed"     # "completed", "diverged: <why>" or "interrupted"
    wall_s: float = 0.0           # wall time of the stepping loop
    extras: dict[str, np.ndarray] = field(default_factory=dict)  # controller-specific series, e.g. tuned q_y
    torque_limit: float = math.inf  # the drives' limit [N m] (inf: none)
    robot: dict = field(default_factory=dict)  # the simulated robot's actual parameters (robot_description)
    changes: tuple[float, ...] = ()  # times the reference path's shape changes (ReferenceSamples.changes) [s]

    @property
    def steps(self) -> int:
        return int(self.t.shape[0])

    @property
    def error(self) -> np.ndarray:
        """(N, 3) tracking error y - r."""
        return self.y - self.reference

    @property
    def completed(self) -> bool:
        return self.status == "completed"
