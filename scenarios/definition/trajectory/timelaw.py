"""Time laws: how far along its path a trajectory is at time t, with the first two
derivatives, both continuous (C2 motion)."""

from __future__ import annotations

import math

import numpy as np

QUINTIC_PEAK_SPEED = 15 / 8              # max of s'(tau) for the minimum-jerk law on [0, 1]
QUINTIC_PEAK_ACCELERATION = 10 / math.sqrt(3)  # max of |s''(tau)|


def ramp_progress(t: np.ndarray, rest: float, motion: float, ramp: float, length: float
                  ) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """Path length s(t), s'(t), s''(t) from 0 to ``length``: at rest for ``rest`` seconds, then
    a sin^2 speed ramp up, cruise, a sin^2 ramp down, all within ``motion`` seconds, at rest."""
    vmax = length / (motion - ramp)   # the two ramps together lose one ramp
    tau = np.clip(t - rest, 0.0, motion)
    w = math.pi / (2 * ramp)
    up, down = np.minimum(tau, ramp), np.clip(tau - (motion - ramp), 0.0, ramp)
    # int_0^a sin^2(w t) dt = a/2 - sin(2 w a)/(4 w)
    s = vmax * (up / 2 - np.sin(2 * w * up) / (4 * w)
                + np.clip(tau - ramp, 0.0, motion - 2 * ramp)
                + down / 2 + np.sin(2 * w * down) / (4 * w))
    ramp_up = tau < ramp
    ramp_down = tau > motion - ramp
    sd = vmax * np.where(ramp_up, np.sin(w * up) ** 2, np.where(ramp_down, np.cos(w * down) ** 2, 1.0))
    sdd = vmax * w * np.where(ramp_up, np.sin(2 * w * up), np.where(ramp_down, -np.sin(2 * w * down), 0.0))
    moving = (t > rest) & (t < rest + motion)
    return s, sd * moving, sdd * moving


def ramp_time_at(s: np.ndarray, rest: float, motion: float, ramp: float, length: float) -> np.ndarray:
    """Times at which ``ramp_progress`` reaches the path lengths s (0 and length: the motion's
    start and end)."""
    fine = rest + np.linspace(0.0, motion, 200001)
    progress = ramp_progress(fine, rest, motion, ramp, length)[0]
    times = np.interp(s, progress, fine)
    times[0], times[-1] = rest, rest + motion
    return times


def quintic(tau: np.ndarray) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """Minimum-jerk rest-to-rest law on tau in [0, 1] (clipped): p = 10 tau^3 - 15 tau^4 +
    6 tau^5 with p', p'' (per unit tau) zero at both ends."""
    tau = np.clip(tau, 0.0, 1.0)
    p = tau**3 * (10 + tau * (-15 + 6 * tau))
    pd = 30 * tau**2 * (1 - tau) ** 2
    pdd = 60 * tau * (1 - tau) * (1 - 2 * tau)
    return p, pd, pdd
