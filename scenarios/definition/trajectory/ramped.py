"""Shared by the parametric kinds (circle, line): a normalised progress p(t) from 0 to 1 with
the S's sin^2 speed ramps, so the motion starts and stops with continuous acceleration."""

from __future__ import annotations

import numpy as np

from scenarios.definition.trajectory.base import check_non_negative, check_positive
from scenarios.definition.trajectory.timelaw import ramp_progress


def check_ramped(rest: float, motion: float, ramp: float) -> None:
    check_non_negative("rest", rest, "s")
    check_positive("motion", motion, "s")
    check_positive("ramp", ramp, "s")
    if not ramp <= motion / 2:
        raise ValueError(f"ramp = {ramp!r}: must lie in (0, motion / 2 = {motion / 2}] s")


def progress(t: np.ndarray, rest: float, motion: float, ramp: float
             ) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """p(t), p'(t), p''(t) with p = 0 before ``rest`` and 1 after ``rest + motion``."""
    return ramp_progress(np.asarray(t, dtype=float), rest, motion, ramp, 1.0)


def ramped_marks(label: str, rest: float, motion: float) -> tuple[tuple[float, str], ...]:
    return ((rest, label), (rest + motion, "stop"))
