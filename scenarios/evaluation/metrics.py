"""Numbers of one run: tracking errors, torque effort and smoothness, overall and in the
parts of the run the paper's claims speak about (segment changes, noise bursts), and the
error split against the noise-free twin (:mod:`scenarios.evaluation.split`)."""

from __future__ import annotations

from dataclasses import asdict, dataclass

import numpy as np

from scenarios.definition.disturbances import in_windows
from scenarios.evaluation.split import NO_SPLIT, ErrorSplit
from scenarios.simulation.runlog import RunLog

AXES = ("x", "y", "psi")
TRANSITION_HALF_WIDTH_S = 0.25  # a segment change "region": +-0.25 s around its time mark
OSCILLATION_HZ = 10.0           # torque "oscillation": its spectral content above this frequency


@dataclass(frozen=True)
class Transients:
    """The tracking transient at segment changes: per change, the RMS position error within
    +-0.25 s minus the steady lag (RMS error over the two adjacent segments outside every
    change window and burst); changes whose window overlaps a burst are excluded."""

    excess: float              # mean over the kept changes [m] (nan if none kept)
    steady: float              # mean steady lag of the kept changes [m]
    kept: int
    excluded: int              # windows overlapping a burst


@dataclass(frozen=True)
class RunMetrics:
    steps: int
    status: str
    rms_error: dict[str, float]          # per axis, m / rad
    max_error: dict[str, float]          # per axis, m / rad
    rms_position_error: float            # sqrt(mean(ex^2 + ey^2)) [m]
    max_position_error: float            # max hypot(ex, ey) [m]
    transition_rms_position_error: float  # the same within +-0.25 s of the segment marks [m]
    transients: Transients
    rms_torque: float                    # over all four drives [N m]
    max_torque: float                    # [N m]
    rms_torque_rate: float               # RMS of (u_k - u_{k-1}) / Ts [N m / s]
    burst_rms_torque_rate: float         # inside the noise windows
    quiet_rms_torque_rate: float         # outside the noise windows
    burst_oscillation: float             # RMS torque content above OSCILLATION_HZ in bursts [N m]
    quiet_oscillation: float             # the same outside the bursts [N m]
    max_loop_violation: float            # [m]
    wall_s: float
    max_abs_torque: float = 0.0          # largest torque the drives applied, after their limits [N m]
    saturated_fraction: float = 0.0      # share of steps with a drive at its torque limit
    saturation_bursts: int = 0           # runs of consecutive saturated steps
    longest_saturation_s: float = 0.0    # the longest of them [s]
    split: ErrorSplit = NO_SPLIT         # lag and disturbance response (nan without the twin)

    def as_dict(self) -> dict:
        return asdict(self)


def _rms(values: np.ndarray) -> float:
    return float(np.sqrt(np.mean(np.square(values)))) if values.size else float("nan")


def change_times(log: RunLog) -> list[float]:
    """Segment changes as the reference declares them (``ReferenceSamples.changes``: for the S
    its line-arc joins, for waypoints each intermediate waypoint; the start from rest and the
    final stop are not changes); none in a run of fewer than two steps."""
    return list(log.changes) if log.steps >= 2 else []


def _change_windows(log: RunLog) -> list[tuple[float, float]]:
    return [(m - TRANSITION_HALF_WIDTH_S, m + TRANSITION_HALF_WIDTH_S) for m in change_times(log)]


def transition_mask(log: RunLog) -> np.ndarray:
    """Steps within TRANSITION_HALF_WIDTH_S of a segment change (:func:`change_times`)."""
    return in_windows(log.t, _change_windows(log))


def transients(log: RunLog, position_error: np.ndarray) -> Transients:
    """The transient at each segment change minus the steady lag of its two segments."""
    marks = [m for m, _ in log.marks]
    windows = _change_windows(log)
    any_change = in_windows(log.t, windows)
    burst = in_windows(log.t, log.noise_windows)
    excess, steady, excluded = [], [], 0
    for start, end in windows:
        if any(a < end and start < b for a, b in log.noise_windows):
            excluded += 1
            continue
        change = 0.5 * (start + end)
        before = max((m for m in marks if m < change - 1e-9), default=log.t[0])
        after = min((m for m in marks if m > change + 1e-9), default=log.t[-1])
        segments = (log.t >= before) & (log.t < after) & ~any_change & ~burst
        if not segments.any():
            excluded += 1
            continue
        level = _rms(position_error[segments])
        excess.append(_rms(position_error[in_windows(log.t, [(start, end)])]) - level)
        steady.append(level)
    def mean(values: list[float]) -> float:
        return float(np.mean(values)) if values else float("nan")
    return Transients(mean(excess), mean(steady), len(excess), excluded)


def oscillation(u: np.ndarray, mask: np.ndarray, Ts: float) -> float:
    """RMS torque content above OSCILLATION_HZ within the masked runs of steps [N m]: each
    contiguous run's torques, linear trend removed, through an FFT; the power above the
    frequency, pooled over runs and drives (Parseval)."""
    power, count = 0.0, 0
    edges = np.flatnonzero(np.diff(np.concatenate(([0], mask.astype(int), [0]))))
    for start, stop in zip(edges[::2], edges[1::2]):
        segment = u[start:stop]
        n = segment.shape[0]
        if n < 8:
            continue
        k = np.arange(n)
        trend = np.polynomial.polynomial.polyfit(k, segment, 1)
        detrended = segment - (trend[0] + np.outer(k, trend[1]))
        spectrum = np.fft.rfft(detrended, axis=0)
        high = np.fft.rfftfreq(n, Ts) > OSCILLATION_HZ
        weight = np.where((np.arange(spectrum.shape[0]) == 0) | (2 * np.arange(spectrum.shape[0]) == n), 1.0, 2.0)
        power += float(np.sum(weight[high, None] * np.abs(spectrum[high]) ** 2)) / n
        count += n * segment.shape[1]
    return float(np.sqrt(power / count)) if count else float("nan")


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


def run_metrics(log: RunLog, split: ErrorSplit = NO_SPLIT) -> RunMetrics:
    """The metrics of a run (``split``: its error split against the noise-free twin); a diverged
    run's last torques may be huge, and their squares then honestly inf (its status says why),
    without a RuntimeWarning."""
    with np.errstate(over="ignore", invalid="ignore"):
        return _run_metrics(log, split)


def _run_metrics(log: RunLog, split: ErrorSplit) -> RunMetrics:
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
        max_position_error=float(np.max(position_error, initial=0.0)),
        transition_rms_position_error=_rms(position_error[transition_mask(log)]),
        transients=transients(log, position_error),
        rms_torque=_rms(log.u),
        max_torque=float(np.max(np.abs(log.u), initial=0.0)),
        rms_torque_rate=_rms(rate),
        burst_rms_torque_rate=_rms(rate[burst]),
        quiet_rms_torque_rate=_rms(rate[~burst]),
        burst_oscillation=oscillation(log.u, burst, log.Ts),
        quiet_oscillation=oscillation(log.u, ~burst, log.Ts),
        max_loop_violation=float(np.max(log.loop_violation, initial=0.0)),
        wall_s=log.wall_s,
        max_abs_torque=float(np.nanmax(np.abs(log.applied), initial=0.0)),
        saturated_fraction=fraction,
        saturation_bursts=bursts,
        longest_saturation_s=longest,
        split=split,
    )
