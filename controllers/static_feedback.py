"""Static state feedback u_k = Kx x_k + Kr r_k (eq. 5; ERRATA 5), e.g. H2 / H-infinity / anisotropic gains."""

from __future__ import annotations

import numpy as np

from controllers.base import NU, NX, NY, check_step_inputs


def _gain(field: str, value: np.ndarray, shape: tuple[int, int]) -> np.ndarray:
    K = np.array(value, dtype=float)
    if K.shape != shape or not np.isfinite(K).all():
        raise ValueError(f"StaticFeedback.{field} has shape {K.shape}: must be a finite {shape} matrix")
    K.flags.writeable = False
    return K


class StaticFeedback:
    """Fixed-gain law of eq. 5 on the reference r_{k+lead}: ``lead`` 0 is eq. 5's r_k; 1 gives the
    static gains the one-step lead of the MPC without preview (which acts on r_{k+1})."""

    def __init__(self, name: str, Kx: np.ndarray, Kr: np.ndarray, lead: int = 0) -> None:
        if lead not in (0, 1):
            raise ValueError(f"StaticFeedback.lead = {lead!r}: must be 0 or 1")
        self.name = name
        self.horizon = lead
        self.Kx = _gain("Kx", Kx, (NU, NX))
        self.Kr = _gain("Kr", Kr, (NU, NY))

    def reset(self) -> None:
        """A static law keeps nothing between steps."""

    def diagnostics(self) -> dict[str, float]:
        return {}

    def step(self, x: np.ndarray, r: np.ndarray) -> np.ndarray:
        x, r = check_step_inputs(x, r, self.horizon)
        return self.Kx @ x + self.Kr @ r[self.horizon]           # eq. 5 (with the lead)
