"""The range checks every settings dataclass uses (robot, synthesis, controllers, scenarios):
each raises ``BadInput`` (a ValueError) whose message names the field, the value and the
allowed range.

They live here, in the base package, because ``robot``, ``synthesis`` and ``controllers`` are
independent of one another (docs/ARCHITECTURE.md): this is the one place all may import.
"""

from __future__ import annotations

import math

import numpy as np

from moving_slide.errors import BadInput


def in_range(value: float, low: float, high: float = math.inf, open_low: bool = False,
             open_high: bool = False) -> bool:
    """Whether ``value`` is finite and lies in the interval from ``low`` to ``high``
    (``high = inf`` is always open)."""
    return math.isfinite(value) and (value > low if open_low else value >= low) and (
        value < high if open_high or high == math.inf else value <= high)


def check_range(name: str, value: float, low: float, high: float = math.inf,
                open_low: bool = False, open_high: bool = False) -> None:
    """``value`` must be finite and lie in the interval: "name = value: must lie in (low, high]"."""
    if not in_range(value, low, high, open_low, open_high):
        left, right = "(" if open_low else "[", ")" if open_high or high == math.inf else "]"
        raise BadInput(f"{name} = {value!r}: must lie in {left}{low}, {high}{right}")


def check_finite_at_least(name: str, value: float, low: float) -> None:
    """``value`` must be a finite number >= ``low`` (the scenario files' wording)."""
    if not in_range(value, low):
        raise BadInput(f"{name}: must be a finite number >= {low:g}, got {value!r}")


def check_positive(name: str, value: float) -> None:
    """``value`` must be a finite number > 0 (the scenario files' wording)."""
    if not in_range(value, 0.0, open_low=True):
        raise BadInput(f"{name}: must be a finite number > 0, got {value!r}")


def whole_multiple(period_name: str, period: float, step_name: str, step: float) -> int:
    """How many ``step`` make one ``period``: a whole number >= 1 (to 1e-9 relative), or
    BadInput. The control period Ts and MuJoCo's physics step both go through it."""
    ratio = period / step
    if not (math.isfinite(ratio) and ratio >= 1.0 and abs(ratio - round(ratio)) <= 1e-9 * ratio):
        raise BadInput(f"{period_name} = {period!r}: must be a whole multiple (>= 1) of "
                       f"{step_name} = {step!r} s, got {ratio:.6g} physics steps per control period")
    return int(round(ratio))


def square_root_weight(name: str, value: object, size: int) -> float | np.ndarray:
    """A square-root weight Q of eq. 9 (controllers) and eq. 13 (synthesis): a finite scalar
    q > 0, meaning q I, returned as a float, or a symmetric positive-definite (size, size)
    matrix, returned as a read-only float array; BadInput otherwise."""
    allowed = f"must be a finite scalar > 0 or a symmetric positive-definite ({size}, {size}) matrix"
    try:
        array = np.array(value, dtype=float)
    except (TypeError, ValueError):
        raise BadInput(f"{name} = {value!r}: {allowed}") from None
    if array.ndim == 0:
        q = float(array)
        if not (math.isfinite(q) and q > 0.0):
            raise BadInput(f"{name} = {value!r}: {allowed}")
        return q
    if (array.shape != (size, size) or not np.isfinite(array).all()
            or not np.allclose(array, array.T, rtol=1e-12, atol=0.0)
            or np.linalg.eigvalsh(array).min() <= 0.0):
        raise BadInput(f"{name} = {array.tolist()!r}: {allowed}")
    array.setflags(write=False)
    return array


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
