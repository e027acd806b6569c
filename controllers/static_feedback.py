"""Static state feedback u_k = Kx x_k + Kr r_k (eq. 5; ERRATA 5), e.g. H2 / H-infinity / anisotropic gains."""

from __future__ import annotations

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
    """Fixed-gain law of eq. 5; uses only the current reference r_k.

    Parameters
    ----------
    name : str
    Kx : array (4, 6)
        State gain.
    Kr : array (4, 3)
        Reference gain, e.g. ``plant.tracking_gain(Kx)`` = -Kx E (ERRATA 6).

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
    """

    horizon = 0

    def __init__(self, name: str, Kx: np.ndarray, Kr: np.ndarray) -> None:
        self.name = name
        self.Kx = _gain("Kx", Kx, (NU, NX))
        self.Kr = _gain("Kr", Kr, (NU, NY))

    def reset(self) -> None:
        """A static law keeps nothing between steps."""

    def diagnostics(self) -> dict[str, float]:
        return {}

    def step(self, x: np.ndarray, r: np.ndarray) -> np.ndarray:
        x, r = check_step_inputs(x, r, self.horizon)
        return self.Kx @ x + self.Kr @ r[0]                      # eq. 5
