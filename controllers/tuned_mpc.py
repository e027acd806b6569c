"""MPC with the output weight Q_y tuned online from the model precision (eqs. 21-22, ERRATA 11).

Estimator: the one-step prediction error e_k = y_k - yhat_k, yhat_k = C (A_{k-1} x_{k-1} +
B_{k-1} u_{k-1}) from the previous step's model, gives the diagonal of C_y = E e e' (eq. 22)
by exponential forgetting: c_k = lam c_{k-1} + (1 - lam) e_k^2, started at the nominal level.

Scale: Q_y is a square-root weight (eq. 9), so the weighting matrix Q_y'Q_y is the one
proportional to the precision C_y^-1 (eq. 21): Q_y = q_nom sigma_nom C_y^(-1/2). At the
nominal prediction-error std sigma_nom this is the identical-settings weight q_nom I; ten
times the noise std gives a tenth of q_nom. Each diagonal element is clipped to
[q_y_min, q_y_max] (eq. 21). Q_u stays constant (III-C).
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np

from controllers.base import NY
from controllers.mpc import MPC, Linearise, MPCSettings
from moving_slide.errors import BadInput


def measurement_noise_error_std(noise_std: float, A: np.ndarray) -> float:
    """RMS std of e_k = y_k - yhat_k caused by white measurement noise of std sigma on every state.

    e_k = C n_k - C A n_{k-1} (exact model), so C_y = sigma^2 (I + C A A' C'); for the
    near-double integrator of eq. 39 this is about sigma sqrt(2 + Ts^2).
    """
    CA = np.asarray(A, dtype=float)[:NY]
    return float(noise_std * math.sqrt(1.0 + np.mean(np.sum(CA**2, axis=1))))


PAPER_MEASUREMENT_STD = 5e-5
"""The paper's measurement noise std on each state (V-B)."""


@dataclass(frozen=True)
class TunedMPCSettings(MPCSettings):
    """The predictive controller's settings (the 'best' MPC of V-B also sets preview=True,
    ERRATA 10) and its online tuning of Q_y; the nominal weight q_y_nominal is the scalar Qy."""

    # sigma_nom of e_k giving Qy; None: derived, in a scenario from its measurement noise
    # through the averaged model (ERRATA 11), alone from the paper's noise through the
    # near-double integrator, PAPER_MEASUREMENT_STD sqrt(2 + Ts^2)
    nominal_error_std: float | None = None
    forgetting: float = 0.95        # lam in (0, 1): memory of about 1 / (1 - lam) = 20 steps
    q_y_min: float = 0.005          # lower element bound of Q_y (eq. 21): q_nom / 10
    q_y_max: float = 0.1            # upper element bound of Q_y (eq. 21): 2 q_nom

    def __post_init__(self) -> None:
        super().__post_init__()
        if not isinstance(self.Qy, float):
            raise BadInput(f"TunedMPCSettings.Qy = {self.Qy!r}: must be a scalar q_y_nominal > 0")
        for name in ("nominal_error_std", "forgetting", "q_y_min", "q_y_max"):
            value = getattr(self, name)
            if name == "nominal_error_std" and value is None:
                continue
            if isinstance(value, bool) or not isinstance(value, (int, float)) or not math.isfinite(value):
                raise BadInput(f"TunedMPCSettings.{name} = {value!r}: must be a finite number")
            object.__setattr__(self, name, float(value))
        if self.nominal_error_std is not None and self.nominal_error_std <= 0.0:
            raise BadInput(f"TunedMPCSettings.nominal_error_std = {self.nominal_error_std!r}: must be > 0")
        if not 0.0 < self.forgetting < 1.0:
            raise BadInput(f"TunedMPCSettings.forgetting = {self.forgetting!r}: must lie in (0, 1)")
        if not 0.0 < self.q_y_min < self.q_y_max:
            raise BadInput(
                f"TunedMPCSettings.q_y_min, q_y_max = {self.q_y_min!r}, {self.q_y_max!r}: "
                "must satisfy 0 < q_y_min < q_y_max"
            )
        if not self.q_y_min <= self.q_y_nominal <= self.q_y_max:
            raise BadInput(
                f"TunedMPCSettings.Qy = {self.q_y_nominal!r}: must lie in "
                f"[q_y_min, q_y_max] = [{self.q_y_min}, {self.q_y_max}]"
            )

    @property
    def q_y_nominal(self) -> float:
        return float(self.Qy)

    @property
    def nominal(self) -> float:
        """sigma_nom: ``nominal_error_std``, or the paper's noise through the near-double
        integrator, PAPER_MEASUREMENT_STD sqrt(2 + Ts^2), when it is None."""
        if self.nominal_error_std is not None:
            return self.nominal_error_std
        return PAPER_MEASUREMENT_STD * math.sqrt(2.0 + self.Ts**2)


class TunedMPC(MPC):
    """MPC whose diagonal Q_y follows the inverse square root of the prediction-error covariance.

    Without noise and with an exact model the prediction error vanishes and Q_y rises to q_y_max.
    """

    def __init__(self, settings: TunedMPCSettings, linearise: Linearise, name: str = "tuned MPC") -> None:
        super().__init__(settings, linearise, name)
        self.tuning = settings
        self.nominal_error_std = settings.nominal
        self.reset()

    def reset(self) -> None:
        super().reset()
        self._variance = np.full(NY, self.nominal_error_std**2)          # diagonal of C_y
        self._q = np.full(NY, self.tuning.q_y_nominal)
        self._predicted: np.ndarray | None = None                         # yhat_k from step k-1

    def _control(self, A: np.ndarray, B: np.ndarray, d: np.ndarray | None, x: np.ndarray, r: np.ndarray
                 ) -> np.ndarray:
        if self._predicted is not None:
            self._update(x[:NY] - self._predicted)
        u = self.solve(A, B, x, r, Qy=self._q, d=d)                        # diagonal Q_y
        predicted = A @ x + B @ u                                          # C (A_k x_k + B_k u_k (+ d_k))
        self._predicted = (predicted if d is None else predicted + d)[:NY]
        return u

    def _update(self, error: np.ndarray) -> None:
        """Forgetting-factor estimate of C_y (eq. 22) and Q_y = q_nom sigma_nom C_y^(-1/2), clipped (eq. 21).

        On Python floats (three: cheaper than numpy calls); a variance that underflowed to 0
        gives q_y_max.
        """
        t = self.tuning
        lam = t.forgetting
        variance = [lam * c + (1.0 - lam) * (e * e) for c, e in zip(self._variance.tolist(), error.tolist())]
        scale = t.q_y_nominal * self.nominal_error_std
        q = [min(max(scale / math.sqrt(c), t.q_y_min), t.q_y_max) if c != 0.0 else t.q_y_max for c in variance]
        self._variance, self._q = np.array(variance), np.array(q)

    def diagnostics(self) -> dict[str, float]:
        """Current diagonal of Q_y, the RMS one-step prediction-error std (and MPC's bound flags)."""
        q_x, q_y, q_psi = self._q.tolist()
        return {"q_y_x": q_x, "q_y_y": q_y, "q_y_psi": q_psi,
                "prediction_error_std": math.sqrt(sum(self._variance.tolist()) / NY), **super().diagnostics()}
