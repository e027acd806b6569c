"""What a design returns, and the closed loop of a gain: no cvxpy here, so a gain read back
from a cache is checked without importing the solver."""

from __future__ import annotations

from dataclasses import dataclass, field

import numpy as np

from synthesis.plant import GeneralisedPlant
from synthesis.sysnorm import StateSpace


@dataclass(frozen=True)
class SynthesisResult:
    """A designed state feedback u = Kx x + Kr r (eq. 5) and how it was obtained.

    ``a`` is the design level (anisotropic) or the level at which ``norms["anisotropic"]`` of
    an H2 / H-infinity closed loop is reported. ``gamma`` is the optimum of the convex problem
    (unscaled); ``norms`` are the regulation closed loop's h2, hinf and anisotropic (at ``a``)
    norms by :mod:`synthesis.sysnorm`. ``solve_s`` is Clarabel's time, ``wall_s`` includes
    building (or fetching the cached) problem, scaling and verification.
    """

    method: str
    a: float
    Kx: np.ndarray
    Kr: np.ndarray
    gamma: float
    status: str
    iterations: int
    solve_s: float
    wall_s: float
    norms: dict[str, float] = field(default_factory=dict)

    def as_dict(self) -> dict[str, object]:
        """JSON-ready summary (the CLI's --json)."""
        return {"method": self.method, "a": self.a, "gamma": self.gamma, "status": self.status,
                "iterations": self.iterations, "solve_s": self.solve_s, "wall_s": self.wall_s,
                "Kx": self.Kx.tolist(), "Kr": self.Kr.tolist(), "norms": dict(self.norms)}


def closed_loop(plant: GeneralisedPlant, Kx: np.ndarray) -> StateSpace:
    """T_zw of u = Kx x on the regulation plant: (A + B Kx, B_xw, C_zx + D_zu Kx, 0) (eq. 7)."""
    return StateSpace(plant.A + plant.B @ Kx, plant.B_xw, plant.C_zx + plant.D_zu @ Kx,
                      np.zeros((plant.m_z, plant.m_w)), plant.Ts)
