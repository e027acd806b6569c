"""Range checks shared by every settings dataclass: each raises ``BadInput`` (a ValueError)
whose message names the field, the value and the allowed range."""

from __future__ import annotations

import math
from moving_slide.errors import BadInput


def check_finite_at_least(name: str, value: float, low: float) -> None:
    """``value`` must be a finite number >= ``low``."""
    if not math.isfinite(value) or value < low:
        raise BadInput(f"{name}: must be a finite number >= {low:g}, got {value!r}")


def check_positive(name: str, value: float) -> None:
    """``value`` must be a finite number > 0."""
    if not math.isfinite(value) or value <= 0.0:
        raise BadInput(f"{name}: must be a finite number > 0, got {value!r}")
