"""The representative model of the anisotropic design: the state-dependent discrete model
(eq. 37) averaged over sampled states, as the paper's eqs. (39)-(40) along the S."""

from __future__ import annotations

import numpy as np

from moving_slide.errors import BadInput
from robot.kinematics import as_array
from robot.slide import MovingSlide


def averaged_model(slide: MovingSlide, y: np.ndarray, yd: np.ndarray, Ts: float) -> tuple[np.ndarray, np.ndarray]:
    """Mean of A_k (6, 6) and B_k (6, 4) over the states (y[k], yd[k]), y and yd (N, 3)."""
    y, yd = as_array(y, "y", (-1, 3)), as_array(yd, "yd", (-1, 3))
    if yd.shape != y.shape or len(y) == 0:
        raise BadInput(f"y {y.shape} and yd {yd.shape} must both be (N, 3) with N >= 1")
    a, b = np.zeros((6, 6)), np.zeros((6, 4))
    for yk, ydk in zip(y, yd):
        ak, bk = slide.discrete_model(yk, ydk, Ts)
        a += ak
        b += bk
    return a / len(y), b / len(y)
