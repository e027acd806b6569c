"""MPC with the output weight Q_y tuned online from the model precision (eqs. 21-22, ERRATA 11).

Estimator: the one-step prediction error e_k = y_k - yhat_k, yhat_k = C (A_{k-1} x_{k-1} +
B_{k-1} u_{k-1}) from the previous step's model, gives the diagonal of C_y = E e e' (eq. 22)
by exponential forgetting: c_k = lam c_{k-1} + (1 - lam) e_k^2, started at the nominal level.

Scale (``weight_law``): Q_y is a square-root weight (eq. 9), so by default ("sqrt") the
weighting matrix Q_y'Q_y is the one proportional to the precision C_y^-1 (eq. 21):
Q_y = q_nom sigma_nom C_y^(-1/2). "eq22" takes eq. 22 literally on the square-root weight:
Q_y = q_nom sigma_nom^2 C_y^-1, so ten times the noise std gives a hundredth of q_nom (before
clipping). At the nominal prediction-error std sigma_nom both give the identical-settings
weight q_nom I. Each diagonal element (with ``covariance = "full"``: each eigenvalue) is
clipped to [q_y_min, q_y_max] (eq. 21). Q_u stays constant (III-C).

Covariance (``covariance``): "diagonal" estimates the three variances only; "full" the whole
3 x 3 C_y = lam C_y + (1 - lam) e e' (started at sigma_nom^2 I), and Q_y is the matrix function
of it (the same law on its eigenvalues, same eigenvectors): correlated prediction errors then
turn the weight away from the axes.
"""

from __future__ import annotations

import math
from collections.abc import Sequence
from dataclasses import dataclass

import numpy as np

from controllers.base import NY
from controllers.mpc import MPC, Linearise, MPCSettings
from moving_slide.errors import BadInput


def measurement_noise_error_std(noise_std: float | Sequence[float], A: np.ndarray) -> float:
    """RMS std of e_k = y_k - yhat_k caused by white measurement noise n_k (ERRATA 11).

    e_k = C n_k - C A n_{k-1} (exact model). With one std sigma on every state,
    C_y = sigma^2 (I + C A A' C'); for the near-double integrator of eq. 39 this is about
    sigma sqrt(2 + Ts^2). With one std sigma_j per state, the RMS over the three outputs of
    sqrt(sigma_i^2 + sum_j (C A)_ij^2 sigma_j^2).
    """
    CA = np.asarray(A, dtype=float)[:NY]
    if isinstance(noise_std, (int, float)):
        return float(noise_std * math.sqrt(1.0 + np.mean(np.sum(CA**2, axis=1))))
    sigma = np.asarray(noise_std, dtype=float)
    return float(np.sqrt(np.mean(sigma[:NY] ** 2 + (CA**2) @ sigma**2)))


WEIGHT_LAWS = {"sqrt": 0.5, "eq22": 1.0}   # Q_y = q_nom (sigma_nom^2 C_y^-1)^power
COVARIANCES = ("diagonal", "full")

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
    weight_law: str = "sqrt"        # "sqrt": Q_y ~ C_y^(-1/2); "eq22": Q_y ~ C_y^-1 (module docstring)
    covariance: str = "diagonal"    # "diagonal" or "full" estimate of C_y

    def __post_init__(self) -> None:
        super().__post_init__()
        if self.weight_law not in WEIGHT_LAWS:
            raise BadInput(f"TunedMPCSettings.weight_law = {self.weight_law!r}: must be one of "
                           f"{', '.join(WEIGHT_LAWS)}")
        if self.covariance not in COVARIANCES:
            raise BadInput(f"TunedMPCSettings.covariance = {self.covariance!r}: must be one of "
                           f"{', '.join(COVARIANCES)}")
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
        self._covariance = np.eye(NY) * self.nominal_error_std**2        # full C_y ("full")
        self._q = np.full(NY, self.tuning.q_y_nominal)
        self._Q = np.eye(NY) * self.tuning.q_y_nominal                    # full Q_y ("full")
        self._predicted: np.ndarray | None = None                         # yhat_k from step k-1

    def _control(self, A: np.ndarray, B: np.ndarray, d: np.ndarray | None, x: np.ndarray, r: np.ndarray
                 ) -> np.ndarray:
        if self._predicted is not None:
            self._update(x[:NY] - self._predicted)
        u = self.solve(A, B, x, r, Qy=self._Q if self.tuning.covariance == "full" else self._q, d=d)
        predicted = A @ x + B @ u                                          # C (A_k x_k + B_k u_k (+ d_k))
        self._predicted = (predicted if d is None else predicted + d)[:NY]
        return u

    def _update(self, error: np.ndarray) -> None:
        """Forgetting-factor estimate of C_y (eq. 22) and Q_y = q_nom sigma_nom C_y^(-1/2), clipped (eq. 21).

        On Python floats (three: cheaper than numpy calls); a variance that underflowed to 0
        gives q_y_max. The other laws / the full covariance: :meth:`_update_general`.
        """
        t = self.tuning
        if t.weight_law != "sqrt" or t.covariance != "diagonal":
            self._update_general(error)
            return
        lam = t.forgetting
        variance = [lam * c + (1.0 - lam) * (e * e) for c, e in zip(self._variance.tolist(), error.tolist())]
        scale = t.q_y_nominal * self.nominal_error_std
        q = [min(max(scale / math.sqrt(c), t.q_y_min), t.q_y_max) if c != 0.0 else t.q_y_max for c in variance]
        self._variance, self._q = np.array(variance), np.array(q)

    def _update_general(self, error: np.ndarray) -> None:
        """Q_y = q_nom (sigma_nom^2 C_y^-1)^p, p = 1/2 ("sqrt") or 1 ("eq22"), of the diagonal or
        the full C_y, eigenvalues clipped to [q_y_min, q_y_max] (a zero variance: q_y_max)."""
        t = self.tuning
        lam, power = t.forgetting, WEIGHT_LAWS[t.weight_law]
        scale = self.nominal_error_std**2

        def law(c: np.ndarray) -> np.ndarray:
            with np.errstate(divide="ignore"):
                q = t.q_y_nominal * np.where(c > 0.0, (scale / np.where(c > 0.0, c, 1.0)) ** power, np.inf)
            return np.clip(q, t.q_y_min, t.q_y_max)

        if t.covariance == "diagonal":
            self._variance = lam * self._variance + (1.0 - lam) * error**2
            self._q = law(self._variance)
            self._Q = np.diag(self._q)
            return
        self._covariance = lam * self._covariance + (1.0 - lam) * np.outer(error, error)
        self._variance = np.diag(self._covariance).copy()
        values, vectors = np.linalg.eigh(self._covariance)
        self._Q = (vectors * law(values)) @ vectors.T
        self._Q = 0.5 * (self._Q + self._Q.T)
        self._q = np.diag(self._Q).copy()

    def diagnostics(self) -> dict[str, float]:
        """Current diagonal of Q_y, the RMS one-step prediction-error std (and MPC's bound flags)."""
        q_x, q_y, q_psi = self._q.tolist()
        return {"q_y_x": q_x, "q_y_y": q_y, "q_y_psi": q_psi,
                "prediction_error_std": math.sqrt(sum(self._variance.tolist()) / NY), **super().diagnostics()}
