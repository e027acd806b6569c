"""The settings of each controller as a scenario file states them (``[controllers.NAME]``):
the controllers' own settings less what the scenario supplies (Ts, a derived nominal noise).
Defaults are the controllers' (the paper's identical settings)."""

from __future__ import annotations

from dataclasses import dataclass

from controllers.mpc import MPCSettings, Weight
from controllers.tuned_mpc import TunedMPCSettings
from moving_slide.checks import check_finite_at_least, check_positive


@dataclass(frozen=True)
class MPCEntry:
    """Predictive controller (eqs. 9-20); Qy, Qu are square-root weights (scalar q -> q I)."""

    horizon: int = MPCSettings.horizon
    Qy: Weight = MPCSettings.Qy
    Qu: Weight = MPCSettings.Qu
    preview: bool = MPCSettings.preview  # ERRATA 10: False is the paper's r_{k+j} = r_{k+1}

    def __post_init__(self) -> None:
        self.settings(0.01)  # MPCSettings does the range checks

    def settings(self, Ts: float) -> MPCSettings:
        return MPCSettings(Ts=Ts, horizon=self.horizon, Qy=self.Qy, Qu=self.Qu, preview=self.preview)


@dataclass(frozen=True)
class TunedMPCEntry(MPCEntry):
    """MPC with Q_y tuned online (eqs. 21-22, ERRATA 11); Qy is the nominal weight."""

    Qy: float = MPCSettings.Qy
    nominal_error_std: float = 0.0  # prediction-error std giving Qy; 0: from noise.measurement_std
    forgetting: float = TunedMPCSettings.forgetting  # forgetting of the error covariance, (0, 1)
    q_y_min: float = TunedMPCSettings.q_y_min        # element bounds of Q_y (eq. 21)
    q_y_max: float = TunedMPCSettings.q_y_max

    def __post_init__(self) -> None:
        check_finite_at_least("nominal_error_std", self.nominal_error_std, 0.0)
        self.tuned_settings(0.01, 1.0)  # TunedMPCSettings does the range checks

    def tuned_settings(self, Ts: float, nominal_error_std: float) -> TunedMPCSettings:
        return TunedMPCSettings(mpc=self.settings(Ts), nominal_error_std=nominal_error_std,
                                forgetting=self.forgetting, q_y_min=self.q_y_min,
                                q_y_max=self.q_y_max)


@dataclass(frozen=True)
class StaticEntry:
    """Static state feedback synthesised offline (eqs. 23-35) on the averaged model."""

    Qy: float = MPCSettings.Qy  # the paper's identical weights
    Qu: float = MPCSettings.Qu
    a: float = 0.25  # mean anisotropy level (the anisotropic design; reported for all)

    def __post_init__(self) -> None:
        check_positive("Qy", self.Qy)
        check_positive("Qu", self.Qu)
        check_finite_at_least("a", self.a, 0.0)
