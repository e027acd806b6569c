"""Range checks shared by the scenario settings: each raises ValueError naming the field,
the value and the allowed range."""

from __future__ import annotations

import math
from collections.abc import Sequence


def check_finite_at_least(name: str, value: float, low: float) -> None:
    if not math.isfinite(value) or value < low:
        raise ValueError(f"{name}: must be a finite number >= {low:g}, got {value!r}")


def check_positive(name: str, value: float) -> None:
    if not math.isfinite(value) or value <= 0.0:
        raise ValueError(f"{name}: must be a finite number > 0, got {value!r}")


def check_windows(name: str, windows: Sequence[tuple[float, float]]) -> None:
    """Windows must be finite, start < end, sorted and not overlapping."""
    previous_end = -math.inf
    for i, (start, end) in enumerate(windows):
        if not (math.isfinite(start) and math.isfinite(end)) or start < 0.0 or start >= end:
            raise ValueError(
                f"{name}[{i}]: must be [start, end] with 0 <= start < end, got [{start!r}, {end!r}]"
            )
        if start < previous_end:
            raise ValueError(
                f"{name}[{i}]: [{start:g}, {end:g}] overlaps the previous window ending at "
                f"{previous_end:g}; windows must be sorted and disjoint"
            )
        previous_end = end
