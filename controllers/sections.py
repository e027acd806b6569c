"""The settings of the static state-feedback controllers as a scenario file states them
(``[controllers.h2]``, ...): the synthesis weights and level. The predictive controllers'
sections are their own settings, ``MPCSettings`` and ``TunedMPCSettings``."""

from __future__ import annotations

from dataclasses import dataclass

from moving_slide.checks import check_finite_at_least, check_positive, check_weight_ratio
from moving_slide.errors import BadInput


@dataclass(frozen=True)
class StaticEntry:
    """Static state feedback synthesised offline (eqs. 23-35) on the averaged model."""

    Qy: float = 0.05  # the paper's identical weights (as MPCSettings')
    Qu: float = 1e-4
    a: float = 0.25   # mean anisotropy level (the anisotropic design; reported for all)
    reference_lead: int = 0  # 0: u = Kx x + Kr r_k (eq. 5); 1: Kr r_{k+1}, the MPC's timing without preview

    def __post_init__(self) -> None:
        if self.reference_lead not in (0, 1) or isinstance(self.reference_lead, bool):
            raise BadInput(f"reference_lead: must be 0 (r_k, eq. 5) or 1 (r_k+1, as the MPC "
                           f"without preview), got {self.reference_lead!r}")
        check_positive("Qy", self.Qy)
        check_positive("Qu", self.Qu)
        check_finite_at_least("a", self.a, 0.0)
        check_weight_ratio(self.Qy, self.Qu)
