"""Stochastic disturbances of a run (ERRATA 8), drawn up front from an explicit seed.

Measurement noise is added to the state the controller sees (the paper's text: "the noise
simulates stochastic influences in the measurement of the robot state"); process disturbance
is a random wrench on the platform held over each control period (the w of eq. 1 entering
the real robot). Both are white Gaussian with a standard deviation that is multiplied by
``amplification`` inside the noise windows (the paper: ten times, in 2.2-3.2, 4.2-5.2,
6.2-7.2 s). Drawing every sample before the run makes a run a pure function of its seed,
whatever the controller does.
"""

from __future__ import annotations

from collections.abc import Sequence
from dataclasses import dataclass

import numpy as np

from moving_slide.checks import check_finite_at_least
from scenarios.definition.checks import check_windows


@dataclass(frozen=True)
class NoiseSettings:
    measurement_std: float = 5e-5      # std of each of the six measured states (m, rad, m/s, rad/s)
    process_std: float = 0.0           # std of the platform wrench components (N, N, N m)
    amplification: float = 10.0        # std factor inside the windows
    windows: tuple[tuple[float, float], ...] = ((2.2, 3.2), (4.2, 5.2), (6.2, 7.2))

    def __post_init__(self) -> None:
        check_finite_at_least("measurement_std", self.measurement_std, 0.0)
        check_finite_at_least("process_std", self.process_std, 0.0)
        check_finite_at_least("amplification", self.amplification, 1.0)
        check_windows("windows", self.windows)

    def level(self, t: np.ndarray) -> np.ndarray:
        """Std multiplier at times ``t``: ``amplification`` inside a window, 1 outside."""
        return np.where(in_windows(t, self.windows), self.amplification, 1.0)


def in_windows(t: np.ndarray, windows: Sequence[tuple[float, float]]) -> np.ndarray:
    """Which times lie in one of the half-open windows [start, end) (to 1e-9 s rounding)."""
    inside = np.zeros(t.shape, dtype=bool)
    for start, end in windows:
        inside |= (t >= start - 1e-9) & (t < end - 1e-9)
    return inside


@dataclass(frozen=True)
class NoiseSamples:
    level: np.ndarray        # (N,) std multiplier at each step
    measurement: np.ndarray  # (N, 6) added to the measured state
    process: np.ndarray      # (N, 3) platform wrench held over step k


def draw_noise(settings: NoiseSettings, t: np.ndarray, seed: int) -> NoiseSamples:
    """All noise of a run at the step times ``t``, from one seeded generator."""
    rng = np.random.default_rng(seed)
    level = settings.level(t)
    measurement = rng.standard_normal((t.size, 6)) * (settings.measurement_std * level)[:, None]
    process = rng.standard_normal((t.size, 3)) * (settings.process_std * level)[:, None]
    return NoiseSamples(level=level, measurement=measurement, process=process)
