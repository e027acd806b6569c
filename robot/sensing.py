"""The robot's sensing as a real Moving Slide's: encoders on the 4 cranks, not a platform tracker.

Each control period the crank angles are quantised to the encoder resolution, the platform
pose is the forward kinematics of the parallel robot from them (4 angles, 3 dof: least squares
by Gauss-Newton on the inverse-kinematics residual, warm-started from the previous pose), the
velocity follows one of two documented rules, and the measured state leaves through a delay
line of whole periods.

Velocity rules
--------------
``"rate"``: the drives' crank rates, quantised to ``resolution / Ts`` (one encoder count per
period, the rate quantum of counting edges over Ts), mapped to the platform by the least-squares
pseudo-inverse of the crank Jacobian at the measured pose: y' = J(y)^+ theta'. Exact without
quantisation. ``"difference"``: the backward difference of measured poses over Ts (an encoder
alone; it lags the true velocity by about Ts / 2). Its first value after ``reset`` differences
against the reset pose.
"""

from __future__ import annotations

import math
from collections import deque

import numpy as np

from moving_slide.errors import BadInput, StateError
from robot.kinematics import CRANKS, Kinematics, as_array, jacobian_from

VELOCITY_RULES = ("rate", "difference")


def quantise(angles: np.ndarray, resolution: float | None) -> np.ndarray:
    """Angles rounded to the nearest multiple of ``resolution`` (None: unchanged); the error of
    each is at most resolution / 2."""
    angles = np.asarray(angles, dtype=float)
    return angles.copy() if resolution is None else resolution * np.round(angles / resolution)


def crank_jacobian(kinematics: Kinematics, y: np.ndarray) -> np.ndarray:
    """J (4, 3) with theta' = J(y) y' for the 4 crank angles (their rows of S, robot.kinematics)."""
    return jacobian_from(kinematics.solve(*y), kinematics.l1, kinematics.l2)[CRANKS]


def crank_angles(kinematics: Kinematics, y: np.ndarray) -> np.ndarray:
    """The 4 crank angles theta1 (4,) at pose y (inverse kinematics)."""
    return np.array([chain.theta1 for chain in kinematics.solve(*y)])


def forward_kinematics(kinematics: Kinematics, theta: np.ndarray, guess: np.ndarray,
                       tolerance: float = 1e-14, max_iterations: int = 50) -> np.ndarray:
    """Pose y (3,) whose crank angles best match ``theta`` (4,) in least squares.

    Gauss-Newton on r(y) = theta1(y) - theta (wrapped to (-pi, pi]) from ``guess``:
    y <- y - J(y)^+ r(y), until the step is below ``tolerance`` (rad or m). ValueError if it
    does not converge or leaves the reachable set.
    """
    y = as_array(guess, "guess", (3,)).copy()
    theta = as_array(theta, "theta", (4,))
    for _ in range(max_iterations):
        chains = kinematics.solve(*y)
        residual = np.array([chain.theta1 for chain in chains]) - theta
        residual = (residual + math.pi) % (2.0 * math.pi) - math.pi
        jac = jacobian_from(chains, kinematics.l1, kinematics.l2)[CRANKS]
        step = np.linalg.lstsq(jac, residual, rcond=None)[0]
        y -= step
        if np.abs(step).max() <= tolerance * max(1.0, np.abs(y).max()):
            return y
    raise StateError(f"forward kinematics from crank angles {theta} did not converge in "
                     f"{max_iterations} Gauss-Newton steps (last step {np.abs(step).max():.3g})")


class DelayLine:
    """Whole-period delay: ``push`` returns the value pushed ``periods`` calls before, and the
    first value pushed until then (the robot was measured as it stood before the run)."""

    def __init__(self, periods: int) -> None:
        if isinstance(periods, bool) or not isinstance(periods, (int, np.integer)) or periods < 0:
            raise BadInput(f"periods = {periods!r}: must be a whole number >= 0")
        self.periods = int(periods)
        self._queue: deque[np.ndarray] = deque()

    def reset(self) -> None:
        self._queue.clear()

    def push(self, value: np.ndarray) -> np.ndarray:
        value = np.array(value, dtype=float)
        if not self._queue:
            self._queue.extend(value.copy() for _ in range(self.periods))
        self._queue.append(value)
        return self._queue.popleft()


class Sensing:
    """Measured platform state x = (y, y') (6,) from the crank encoders, each period.

    Parameters
    ----------
    kinematics : the robot's geometry (known to the controller as to the robot).
    Ts : control period [s].
    resolution : encoder resolution [rad]; None: exact angles.
    delay : whole periods by which the measured state lags.
    velocity : "rate" or "difference" (module docstring).

    Examples
    --------
    >>> import numpy as np
    >>> from robot import MovingSlide
    >>> slide = MovingSlide()
    >>> sensing = Sensing(slide.kinematics, Ts=0.01)
    >>> sensing.reset(np.zeros(3))
    >>> y = np.array([0.01, -0.02, 0.03])
    >>> theta, rate = slide.inverse_kinematics(y)[3::2], np.zeros(4)
    >>> bool(np.allclose(sensing.measure(theta, rate)[:3], y, atol=1e-12))
    True
    """

    def __init__(self, kinematics: Kinematics, Ts: float, resolution: float | None = None,
                 delay: int = 0, velocity: str = "rate") -> None:
        if not (isinstance(Ts, (int, float)) and math.isfinite(Ts) and Ts > 0.0):
            raise BadInput(f"Ts = {Ts!r}: must lie in (0, inf) s")
        if resolution is not None and not (math.isfinite(resolution) and resolution > 0.0):
            raise BadInput(f"encoder_resolution = {resolution!r}: must lie in (0, inf) rad or be None")
        if velocity not in VELOCITY_RULES:
            raise BadInput(f"velocity = {velocity!r}: must be one of {list(VELOCITY_RULES)}")
        self.kinematics, self.Ts, self.resolution, self.velocity = kinematics, float(Ts), resolution, velocity
        self.delay_line = DelayLine(delay)
        self._pose = np.zeros(3)

    def reset(self, y: np.ndarray) -> None:
        """Start from pose y (3,) (the warm start of the first forward kinematics); empty delay."""
        self._pose = as_array(y, "y", (3,)).copy()
        self.delay_line.reset()

    def measure(self, theta: np.ndarray, theta_rate: np.ndarray) -> np.ndarray:
        """The measured state (6,) from true crank angles and rates (4,), after the delay."""
        pose = forward_kinematics(self.kinematics, quantise(theta, self.resolution), self._pose)
        if self.velocity == "rate":
            step = None if self.resolution is None else self.resolution / self.Ts
            rate = quantise(as_array(theta_rate, "theta_rate", (4,)), step)
            velocity = np.linalg.lstsq(crank_jacobian(self.kinematics, pose), rate, rcond=None)[0]
        else:
            velocity = (pose - self._pose) / self.Ts
        self._pose = pose
        return self.delay_line.push(np.concatenate((pose, velocity)))
