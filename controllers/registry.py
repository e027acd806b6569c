"""The controllers, by name: one line each.

A registration names the controller's settings section (the dataclass of
``[controllers.NAME]`` in a scenario file) and how it is built from those settings and a
``BuildContext`` (what the scenario supplies: the sampling period, the robot's model, static
gains). The static controllers are one per synthesis method of :mod:`synthesis.registry`,
so a new method is a new controller with no line here. The CLI's choices, the scenario
files' sections, ``compare`` and the benchmarks all read ``CONTROLLERS``.
"""

from __future__ import annotations

from collections.abc import Callable
from dataclasses import dataclass
from typing import Any, Protocol

import numpy as np

from controllers.base import Controller
from controllers.mpc import MPC, Linearise
from controllers.sections import MPCEntry, StaticEntry, TunedMPCEntry
from controllers.static_feedback import StaticFeedback
from controllers.tuned_mpc import TunedMPC, measurement_noise_error_std
from synthesis.registry import METHODS


class Gain(Protocol):
    Kx: np.ndarray
    Kr: np.ndarray


class BuildContext(Protocol):
    """What building a controller needs from the scenario it runs in."""

    Ts: float
    measurement_std: float

    def linearise(self) -> Linearise:
        """(y, y') -> (A_k, B_k) of eqs. 37-38 at Ts."""
        ...

    def averaged_model(self) -> tuple[np.ndarray, np.ndarray]:
        """(A, B) averaged along the scenario's trajectory (eqs. 39-40)."""
        ...

    def static_gain(self, method: str, settings: StaticEntry) -> Gain:
        """The gain of a synthesis method with these settings (eqs. 23-35)."""
        ...


@dataclass(frozen=True)
class Registration:
    """A controller by name: its settings section and its builder."""

    settings: type
    build: Callable[[str, Any, BuildContext], Controller]
    summary: str


def _mpc(name: str, settings: MPCEntry, context: BuildContext) -> Controller:
    return MPC(settings.settings(context.Ts), context.linearise(), name=name)


def _tuned_mpc(name: str, settings: TunedMPCEntry, context: BuildContext) -> Controller:
    nominal = settings.nominal_error_std
    if nominal == 0.0:
        # ERRATA 11: the nominal measurement noise gives the identical-settings weight
        A, _ = context.averaged_model()
        nominal = measurement_noise_error_std(context.measurement_std, A)
    linearise = context.linearise()
    return TunedMPC(settings.tuned_settings(context.Ts, nominal), linearise, name=name)


def _static(name: str, settings: StaticEntry, context: BuildContext) -> Controller:
    gain = context.static_gain(name, settings)
    return StaticFeedback(name, gain.Kx, gain.Kr)


CONTROLLERS: dict[str, Registration] = {
    "mpc": Registration(MPCEntry, _mpc, "predictive control, re-linearised every step (eqs. 9-20)"),
    "mpc-tuned": Registration(TunedMPCEntry, _tuned_mpc,
                              "predictive control with Q_y tuned online (eqs. 21-22)"),
    **{method: Registration(StaticEntry, _static, f"static state feedback, {spec.summary}")
       for method, spec in METHODS.items()},
}
