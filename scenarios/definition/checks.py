"""Range checks of the scenario settings beyond the shared ones of :mod:`moving_slide.checks`:
each raises ValueError naming the field, the value and the allowed range."""

from __future__ import annotations

import math
from collections.abc import Sequence

from moving_slide.errors import BadInput


def check_windows(name: str, windows: Sequence[tuple[float, float]]) -> None:
    """Windows must be finite, start < end, sorted and not overlapping."""
    previous_end = -math.inf
    for i, (start, end) in enumerate(windows):
        if not (math.isfinite(start) and math.isfinite(end)) or start < 0.0 or start >= end:
            raise BadInput(
                f"{name}[{i}]: must be [start, end] with 0 <= start < end, got [{start!r}, {end!r}]"
            )
        if start < previous_end:
            raise BadInput(
                f"{name}[{i}]: [{start:g}, {end:g}] overlaps the previous window ending at "
                f"{previous_end:g}; windows must be sorted and disjoint"
            )
        previous_end = end

