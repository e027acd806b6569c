"""Numbers of one run: tracking errors, torque effort and smoothness, overall and in the
parts of the run the paper's claims speak about (segment changes, noise bursts)."""

from __future__ import annotations

from dataclasses import asdict, dataclass

import numpy as np

from scenarios.definition.disturbances import in_windows
from scenarios.simulation.runlog import RunLog

AXES = ("x", "y", "psi")
TRANSITION_HALF_WIDTH_S = 0.25  # a segment change "region": +-0.25 s around its time mark


@dataclass(frozen=True)
class RunMetrics:
    steps: int
    status: str
    rms_error: dict[str, float]          # per axis, m / rad
    max_error: dict[str, float]          # per axis, m / rad
    rms_position_error: float            # sqrt(mean(ex^2 + ey^2)) [m]
    transition_rms_position_error: float  # the same within +-0.25 s of the segment marks [m]
    rms_torque: float                    # over all four drives [N m]
    max_torque: float                    # [N m]
    rms_torque_rate: float               # RMS of (u_k - u_{k-1}) / Ts [N m / s]
    burst_rms_torque_rate: float         # inside the noise windows
    quiet_rms_torque_rate: float         # outside the noise windows
    max_loop_violation: float            # [m]
    wall_s: float
    max_abs_torque: float = 0.0          # largest torque the drives applied, after their limits [N m]
    saturated_fraction: float = 0.0      # share of steps with a drive at its torque limit
    saturation_bursts: int = 0           # runs of consecutive saturated steps
    longest_saturation_s: float = 0.0    # the longest of them [s]

    def as_dict(self) -> dict:
        return asdict(self)


def _rms(values: np.ndarray) -> float:
    return float(np.sqrt(np.mean(np.square(values)))) if values.size else float("nan")


def transition_mask(log: RunLog) -> np.ndarray:
    """Steps within TRANSITION_HALF_WIDTH_S of a segment change, as the reference declares
    them (``ReferenceSamples.changes``: for the S its line-arc joins, for waypoints each
    intermediate waypoint; the start from rest and the final stop are not changes)."""
    windows = [(m - TRANSITION_HALF_WIDTH_S, m + TRANSITION_HALF_WIDTH_S) for m in log.changes]
    return in_windows(log.t, windows)


SATURATION_TOLERANCE = 1e-9  # relative: a drive within it of the limit is saturated


def saturation(log: RunLog) -> tuple[float, int, float]:
    """(share of stepped steps with a drive at its limit, number of bursts, longest burst [s])."""
    stepped = np.isfinite(log.applied).all(axis=1)
    if not np.isfinite(log.torque_limit) or not stepped.any():
        return 0.0, 0, 0.0
    at_limit = np.abs(log.applied[stepped]).max(axis=1) >= log.torque_limit * (1.0 - SATURATION_TOLERANCE)
    edges = np.diff(np.concatenate(([0], at_limit.astype(np.int8), [0])))
    lengths = np.flatnonzero(edges == -1) - np.flatnonzero(edges == 1)
    return float(at_limit.mean()), int(lengths.size), float(lengths.max(initial=0) * log.Ts)


def run_metrics(log: RunLog) -> RunMetrics:
    """The metrics of a run; a diverged run's last torques may be huge, and their squares then
    honestly inf (its status says why), without a RuntimeWarning."""
    with np.errstate(over="ignore", invalid="ignore"):
        return _run_metrics(log)


def _run_metrics(log: RunLog) -> RunMetrics:
    error = log.error
    position_error = np.hypot(error[:, 0], error[:, 1])
    rate = np.diff(log.u, axis=0, prepend=log.u[:1]) / log.Ts
    burst = in_windows(log.t, log.noise_windows)
    fraction, bursts, longest = saturation(log)
    return RunMetrics(
        steps=log.steps,
        status=log.status,
        rms_error={axis: _rms(error[:, i]) for i, axis in enumerate(AXES)},
        max_error={axis: float(np.max(np.abs(error[:, i]), initial=0.0)) for i, axis in enumerate(AXES)},
        rms_position_error=_rms(position_error),
        transition_rms_position_error=_rms(position_error[transition_mask(log)]),
        rms_torque=_rms(log.u),
        max_torque=float(np.max(np.abs(log.u), initial=0.0)),
        rms_torque_rate=_rms(rate),
        burst_rms_torque_rate=_rms(rate[burst]),
        quiet_rms_torque_rate=_rms(rate[~burst]),
        max_loop_violation=float(np.max(log.loop_violation, initial=0.0)),
        wall_s=log.wall_s,
        max_abs_torque=float(np.nanmax(np.abs(log.applied), initial=0.0)),
        saturated_fraction=fraction,
        saturation_bursts=bursts,
        longest_saturation_s=longest,
    )
