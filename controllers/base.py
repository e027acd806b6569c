"""The controller interface shared by the predictive and the static state-feedback laws."""

from __future__ import annotations

from typing import Protocol, runtime_checkable

import numpy as np

from moving_slide.errors import BadInput, StateError
from robot.kinematics import all_finite

NX, NU, NY = 6, 4, 3   # state x = (y, y'), 4 drive torques, pose y = (x_c, y_c, psi_c)


@runtime_checkable
class Controller(Protocol):
    """u_k = controller.step(x_k, (r_k, ..., r_{k+horizon}))."""

    name: str

    @property
    def horizon(self) -> int:
        """How many future references step() uses (0 for a static law)."""
        ...

    def reset(self) -> None:
        """Forget everything learnt from earlier steps."""
        ...

    def step(self, x: np.ndarray, r: np.ndarray) -> np.ndarray:
        """Control u_k (4,) from the measured state x_k (6,) and r (horizon + 1, 3), r[j] = r_{k+j}."""
        ...

    def diagnostics(self) -> dict[str, float]:
        """Numbers of the last step worth logging, e.g. a tuned weight (empty for most laws)."""
        ...


def check_step_inputs(x: np.ndarray, r: np.ndarray, horizon: int) -> tuple[np.ndarray, np.ndarray]:
    """Validate step() arguments: x finite (6,), r finite (horizon + 1, 3); BadInput for a
    wrong shape or reference, StateError for a non-finite state."""
    x = np.asarray(x, dtype=float)
    r = np.asarray(r, dtype=float)
    if x.shape != (NX,) or not all_finite(x):
        error = BadInput if x.shape != (NX,) else StateError   # a non-finite state: diverged
        raise error(f"x has shape {x.shape}: must be a finite ({NX},) state (y, y')")
    if r.shape != (horizon + 1, NY) or not all_finite(r):
        raise BadInput(
            f"r has shape {r.shape}: must be a finite ({horizon + 1}, {NY}) window "
            f"(r_k, ..., r_(k+{horizon})) for horizon {horizon}"
        )
    return x, r
