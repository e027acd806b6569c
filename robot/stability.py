"""Predicted closed-loop stability of a static gain u = Kx x on a mismatched robot.

The gain was designed on the nominal robot's averaged model; the prediction puts it on the
averaged model (eqs. 39-40, :func:`robot.averaged_model`) of the robot the MuJoCo plant
simulates, ``MovingSlide(params, differences)``, along the same poses: the closed loop
A + B Kx (eq. 7) is stable when its spectral radius is below 1. Joint damping and friction are
not in that model (f, g of eq. 36 have neither), so only the inertial keys move the prediction.
"""

from __future__ import annotations

import dataclasses
import itertools
from collections.abc import Callable

import numpy as np

from moving_slide.errors import BadInput
from robot.averaged import averaged_model
from robot.differences import NO_DIFFERENCES, PlantDifferences
from robot.parameters import SlideParameters
from robot.slide import MovingSlide

Path = Callable[[float], PlantDifferences]
"""A one-parameter family of differences: the value of a mismatch -> the differences."""


def along(key: str, base: PlantDifferences = NO_DIFFERENCES) -> Path:
    """The differences ``base`` with the number ``key`` (e.g. "payload_mass", "mass_scale") set."""
    if key not in PlantDifferences.__dataclass_fields__ or key in ("payload_offset", "randomise"):
        raise BadInput(f"key = {key!r}: must be a numeric field of PlantDifferences")
    return lambda value: dataclasses.replace(base, **{key: value})


def platform_scale(params: SlideParameters, base: PlantDifferences = NO_DIFFERENCES) -> Path:
    """A platform ``value`` times as heavy as modelled, in mass and yaw inertia alike (a
    payload of (value - 1) times the platform's, on its centre): 0.95 is "5 % lighter"."""
    return lambda value: dataclasses.replace(base, payload_mass=(value - 1.0) * params.platform_mass,
                                             payload_inertia=(value - 1.0) * params.platform_inertia)


def closed_loop_radius(slide: MovingSlide, Kx: np.ndarray, y: np.ndarray, yd: np.ndarray,
                       Ts: float) -> float:
    """Spectral radius of A + B Kx, (A, B) the averaged model of ``slide`` over (y, yd) (N, 3).

    Examples
    --------
    >>> import numpy as np
    >>> slide = MovingSlide()
    >>> A, B = slide.discrete_model(np.zeros(3), np.zeros(3), 0.01)
    >>> Kx = -np.linalg.pinv(B[3:]) @ np.hstack((np.eye(3) * 20.0, np.eye(3) * 0.5))  # a PD law
    >>> round(closed_loop_radius(slide, Kx, np.zeros((1, 3)), np.zeros((1, 3)), 0.01), 3)
    0.775
    """
    A, B = averaged_model(slide, y, yd, Ts)
    Kx = np.asarray(Kx, dtype=float)
    if Kx.shape != (B.shape[1], A.shape[0]):
        raise BadInput(f"Kx has shape {Kx.shape}, expected {(B.shape[1], A.shape[0])}")
    return float(np.abs(np.linalg.eigvals(A + B @ Kx)).max())


def stability_boundary(params: SlideParameters, Kx: np.ndarray, y: np.ndarray, yd: np.ndarray,
                       Ts: float, path: Path, stable: float, unstable: float,
                       tolerance: float = 1e-4) -> float:
    """The value where the predicted closed-loop spectral radius on ``MovingSlide(params,
    path(value))`` crosses 1, by bisection between a ``stable`` and an ``unstable`` value, to
    within ``tolerance`` (the value's unit). ValueError if the two do not bracket a crossing."""
    if not tolerance > 0.0:
        raise BadInput(f"tolerance = {tolerance!r}: must lie in (0, inf)")

    def radius(value: float) -> float:
        return closed_loop_radius(MovingSlide(params, path(value)), Kx, y, yd, Ts)

    low, high = radius(stable), radius(unstable)
    if not (low < 1.0 <= high):
        raise BadInput(f"values {stable!r} and {unstable!r} do not bracket the boundary: "
                         f"closed-loop spectral radius {low:.6f} and {high:.6f}, need < 1 and >= 1")
    while abs(unstable - stable) > tolerance:
        middle = 0.5 * (stable + unstable)
        if radius(middle) < 1.0:
            stable = middle
        else:
            unstable = middle
    return 0.5 * (stable + unstable)


def largest_stable(params: SlideParameters, Kx: np.ndarray, y: np.ndarray, yd: np.ndarray,
                   Ts: float, path: Path, nominal: float, limit: float, steps: int = 20,
                   tolerance: float = 1e-4) -> float | None:
    """The boundary met first going from ``nominal`` towards ``limit`` in ``steps`` equal steps
    (then bisected, :func:`stability_boundary`), or None if stable all the way to ``limit``.

    Examples
    --------
    >>> import numpy as np
    >>> from robot import SlideParameters
    >>> slide = MovingSlide()
    >>> A, B = slide.discrete_model(np.zeros(3), np.zeros(3), 0.01)
    >>> Kx = -np.linalg.pinv(B[3:]) @ np.hstack((np.eye(3) * 20.0, np.eye(3) * 1.8))
    >>> poses = np.zeros((1, 3))
    >>> edge = largest_stable(SlideParameters(), Kx, poses, poses, 0.01, along("mass_scale"), 1.0, 0.2)
    >>> 0.2 < edge < 1.0
    True
    """
    if not (isinstance(steps, int) and steps >= 1):
        raise BadInput(f"steps = {steps!r}: must be a whole number >= 1")
    values = np.linspace(nominal, limit, steps + 1)
    for previous, value in itertools.pairwise(values):
        if closed_loop_radius(MovingSlide(params, path(float(value))), Kx, y, yd, Ts) >= 1.0:
            return stability_boundary(params, Kx, y, yd, Ts, path, float(previous), float(value), tolerance)
    return None
