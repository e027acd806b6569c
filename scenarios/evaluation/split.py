"""The error split: a run's error = its noise-free twin's error (the deterministic lag) +
the disturbance response (run minus twin), for the pose and the torques.

The attenuation ratio is the RMS of the disturbance-induced weighted output
``z_d = [Qy (y - y_twin); Qu (u - u_twin)]`` (eq. 13, the controller's own square-root
weights) over the RMS of the disturbance ``w`` (RMS of a vector sequence: the root of the
mean of ``|v_k|^2``), the run-time counterpart of the linear closed loop's power gain
(``synthesis.attenuation``). ``w`` is the process disturbance when that stream is on, else
the measurement noise, else the platform wrench: the first active of ``RATIO_STREAMS``.
"""

from __future__ import annotations

from dataclasses import asdict, dataclass

import numpy as np

from scenarios.definition.disturbances import in_windows
from scenarios.simulation.runlog import RunLog
from scenarios.simulation.twin import Twin

RATIO_STREAMS = ("process", "measurement", "wrench")
NAN = float("nan")


def _rms(values: np.ndarray) -> float:
    """sqrt(mean over rows of the squared norm of a row) (a 1-D array: of the values)."""
    if values.size == 0:
        return NAN
    squared = np.square(values) if values.ndim == 1 else np.sum(np.square(values), axis=1)
    return float(np.sqrt(np.mean(squared)))


def weight_matrix(q: object, size: int) -> np.ndarray:
    """A square-root weight (scalar q: q I, or a matrix) as a (size, size) array."""
    q = np.asarray(q, dtype=float)
    return q * np.eye(size) if q.ndim == 0 else q


@dataclass(frozen=True)
class ErrorSplit:
    """Both parts of the error; RMS over the steps both runs completed, bursts: inside the
    amplified windows."""

    lag_rms_position: float             # twin: sqrt(mean(ex^2 + ey^2)) [m]
    lag_rms_angle: float                # twin [rad]
    disturbance_rms_position: float     # run - twin [m]
    disturbance_rms_angle: float        # [rad]
    disturbance_rms_torque: float       # RMS over the four drives of u - u_twin [N m]
    disturbance_rms_torque_rate: float  # RMS of d(u - u_twin)/dt [N m / s]
    burst_disturbance_rms_position: float  # inside the bursts [m]
    attenuation_ratio: float            # RMS z_d / RMS w (module docstring)
    ratio_stream: str                   # the stream w of the ratio
    disturbance_rms: float              # RMS |w_k| of that stream (its units)

    def as_dict(self) -> dict:
        return asdict(self)


NO_SPLIT = ErrorSplit(NAN, NAN, NAN, NAN, NAN, NAN, NAN, NAN, "", NAN)


def error_split(log: RunLog, twin: Twin, Qy: object, Qu: object) -> ErrorSplit:
    """The split of ``log`` against its ``twin`` with the controller's weights (Qy, Qu); a
    diverged run's huge last torques give honestly inf squares, without a RuntimeWarning."""
    with np.errstate(over="ignore", invalid="ignore"):
        return _error_split(log, twin, Qy, Qu)


def _error_split(log: RunLog, twin: Twin, Qy: object, Qu: object) -> ErrorSplit:
    n = min(log.steps, twin.y.shape[0])
    if n == 0:
        return NO_SPLIT
    lag = twin.y[:n] - log.reference[:n]
    response = log.y[:n] - twin.y[:n]
    du = log.u[:n] - twin.u[:n]
    rate = np.diff(du, axis=0, prepend=du[:1]) / log.Ts
    burst = in_windows(log.t[:n], log.noise_windows)
    stream = next((s for s in RATIO_STREAMS if s in log.disturbances), "")
    w = log.disturbances[stream][:n] if stream else np.zeros((n, 0))
    z = np.hstack((response @ weight_matrix(Qy, 3).T, du @ weight_matrix(Qu, 4).T))
    w_rms = _rms(w) if stream else NAN
    return ErrorSplit(
        lag_rms_position=_rms(lag[:, :2]),
        lag_rms_angle=_rms(lag[:, 2]),
        disturbance_rms_position=_rms(response[:, :2]),
        disturbance_rms_angle=_rms(response[:, 2]),
        disturbance_rms_torque=float(np.sqrt(np.mean(np.square(du)))),
        disturbance_rms_torque_rate=float(np.sqrt(np.mean(np.square(rate)))),
        burst_disturbance_rms_position=_rms(response[burst, :2]) if burst.any() else NAN,
        attenuation_ratio=_rms(z) / w_rms if stream and w_rms > 0 else NAN,
        ratio_stream=stream,
        disturbance_rms=w_rms,
    )
