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


MAX_WEIGHT_RATIO = 1e8  # (Qy / Qu)^2 <= 1e16: the design's Hessian stays within double precision


def check_weight_ratio(qy: float, qu: float) -> None:
    """The weights' ratio bounds the condition of the design problem: the cost's Hessian has
    terms Qy^2 and Qu^2 side by side, so beyond (Qy / Qu)^2 = 1 / eps ~ 1e16 (either way) one of
    them is lost in rounding and no design can be trusted."""
    ratio = qy / qu
    if not 1.0 / MAX_WEIGHT_RATIO <= ratio <= MAX_WEIGHT_RATIO:
        raise BadInput(f"Qy / Qu = {qy:g} / {qu:g} = {ratio:.3g}: must lie in "
                         f"[{1 / MAX_WEIGHT_RATIO:g}, {MAX_WEIGHT_RATIO:g}] (beyond, (Qy / Qu)^2 "
                         f"exceeds 1 / machine epsilon and the design is lost in rounding)")
