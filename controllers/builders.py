"""How each registered controller is built from its settings section and what the scenario
supplies (a ``BuildContext``): the builders that :mod:`controllers.registry` names."""

from __future__ import annotations

import dataclasses
from typing import Protocol

import numpy as np

from controllers.base import Controller
from controllers.mpc import MPC, AffineLinearise, Linearise, MPCSettings
from controllers.sections import StaticEntry
from controllers.static_feedback import StaticFeedback
from controllers.tuned_mpc import TunedMPC, TunedMPCSettings, measurement_noise_error_std


class Gain(Protocol):
    Kx: np.ndarray
    Kr: np.ndarray


class BuildContext(Protocol):
    """What building a controller needs from the scenario it runs in."""

    Ts: float
    measurement_std: float | tuple[float, ...]  # one std for every measured state, or one each
    torque_limit: float  # [N m] each drive's limit, known to every controller (inf: none)

    def linearise(self, model: str = "sdc") -> Linearise | AffineLinearise:
        """The model at Ts: "sdc", (y, y') -> (A_k, B_k) of eqs. 37-38; "jacobian",
        (y, y', u_{k-1}) -> (A_k, B_k, x_{k+1}) (robot.jacobian)."""
        ...

    def averaged_model(self) -> tuple[np.ndarray, np.ndarray]:
        """(A, B) averaged along the scenario's trajectory (eqs. 39-40)."""
        ...

    def static_gain(self, method: str, settings: StaticEntry) -> Gain:
        """The gain of a synthesis method with these settings (eqs. 23-35)."""
        ...


def mpc(name: str, settings: MPCSettings, context: BuildContext) -> Controller:
    return MPC(dataclasses.replace(settings, Ts=context.Ts), context.linearise(settings.model), name=name)


def tuned_mpc(name: str, settings: TunedMPCSettings, context: BuildContext) -> Controller:
    nominal = settings.nominal_error_std
    if nominal is None:
        # ERRATA 11: the nominal measurement noise gives the identical-settings weight
        A, _ = context.averaged_model()
        nominal = measurement_noise_error_std(context.measurement_std, A)
    settings = dataclasses.replace(settings, Ts=context.Ts, nominal_error_std=nominal)
    return TunedMPC(settings, context.linearise(settings.model), name=name)


def static(name: str, settings: StaticEntry, context: BuildContext) -> Controller:
    """The static gain of synthesis method ``name`` (eq. 5), clipped at the drives' limit."""
    gain = context.static_gain(name, settings)
    return StaticFeedback(name, gain.Kx, gain.Kr, settings.reference_lead, torque_limit=context.torque_limit)
