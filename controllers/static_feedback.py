"""Static state feedback u_k = Kx x_k + Kr r_k (eq. 5; ERRATA 5), e.g. H2 / H-infinity / anisotropic
gains, clipped to the drives' torque limit when one is given (a saturating drive)."""

from __future__ import annotations

import math

import numpy as np

from controllers.base import NU, NX, NY, check_step_inputs
from moving_slide.errors import BadInput


def _gain(field: str, value: np.ndarray, shape: tuple[int, int]) -> np.ndarray:
    K = np.array(value, dtype=float)
    if K.shape != shape or not np.isfinite(K).all():
        raise BadInput(f"StaticFeedback.{field} has shape {K.shape}: must be a finite {shape} matrix")
    K.flags.writeable = False
    return K


class StaticFeedback:
    """Fixed-gain law of eq. 5 on the reference r_{k+lead}.

    Parameters
    ----------
    name : str
    Kx : array (4, 6)
        State gain.
    Kr : array (4, 3)
        Reference gain, e.g. ``plant.tracking_gain(Kx)`` = -Kx E (ERRATA 6).
    lead : int
        0: eq. 5's r_k; 1: r_{k+1}, the one-step lead of the MPC without preview (which acts
        on r_{k+1}).
    torque_limit : float
        [N m] each drive's torque is clipped to [-limit, limit] (inf: no clip).

    Examples
    --------
    >>> import numpy as np
    >>> from synthesis.plant import paper_plant
    >>> from synthesis.statefbk import design
    >>> gain = design(paper_plant(), "h2")
    >>> law = StaticFeedback("h2", gain.Kx, gain.Kr)
    >>> x = np.r_[0.001, 0.0, 0.0, 0.0, 0.0, 0.0]
    >>> bool(np.allclose(law.step(x, np.array([[0.001, 0.0, 0.0]])), 0.0))  # at the reference
    True
    >>> law = StaticFeedback("p", -np.eye(4, 6), np.zeros((4, 3)), torque_limit=0.5)
    >>> law.step(np.array([2.0, -0.1, 0.0, 0.0, 0.0, 0.0]), np.zeros((1, 3))).tolist()
    [-0.5, 0.1, 0.0, 0.0]
    """

    def __init__(self, name: str, Kx: np.ndarray, Kr: np.ndarray, lead: int = 0,
                 torque_limit: float = math.inf) -> None:
        if lead not in (0, 1):
            raise BadInput(f"StaticFeedback.lead = {lead!r}: must be 0 or 1")
        self.name = name
        self.horizon = lead
        self.Kx = _gain("Kx", Kx, (NU, NX))
        self.Kr = _gain("Kr", Kr, (NU, NY))
        if not torque_limit > 0.0:
            raise BadInput(f"StaticFeedback.torque_limit = {torque_limit!r}: must lie in (0, inf] N m")
        self.torque_limit = float(torque_limit)

    def reset(self) -> None:
        """A static law keeps nothing between steps."""

    def diagnostics(self) -> dict[str, float]:
        return {}

    def step(self, x: np.ndarray, r: np.ndarray) -> np.ndarray:
        x, r = check_step_inputs(x, r, self.horizon)
        u = self.Kx @ x + self.Kr @ r[self.horizon]                  # eq. 5 (with the lead)
        if self.torque_limit == math.inf:
            return u
        return np.clip(u, -self.torque_limit, self.torque_limit)
