"""The five controllers of a scenario, by name: mpc, mpc-tuned (both re-linearising the
Pinocchio model every step: eqs. 37-38, or the exact discrete Jacobian with model = "jacobian";
constrained to the drives' limits if asked) and the static h2, hinf, anisotropic gains
(clipped at the drives' torque limit). All of them know the nominal robot ``[robot]`` only."""

from __future__ import annotations

from typing import TYPE_CHECKING

import numpy as np

from controllers import MPC, Controller, StaticFeedback, TunedMPC, measurement_noise_error_std
from robot import MovingSlide
from robot.jacobian import JacobianModel
from scenarios.definition.settings import CONTROLLERS, Scenario
from scenarios.simulation.gains import averaged_plant_matrices, scenario_gains
from scenarios.definition.tables import did_you_mean

if TYPE_CHECKING:  # annotations only: synthesis.statefbk imports cvxpy
    from synthesis.statefbk import SynthesisResult


def check_controller_name(name: str) -> str:
    if name not in CONTROLLERS:
        raise ValueError(f"controller {name!r} is unknown{did_you_mean(name, CONTROLLERS)}; "
                         f"allowed: {', '.join(CONTROLLERS)}")
    return name


def nominal_error_std(scenario: Scenario) -> float:
    """The tuned MPC's nominal prediction-error std from the measurement noise (ERRATA 11):
    one std for every channel as measurement_noise_error_std; per channel, the RMS over the
    three outputs of sqrt(sigma_i^2 + sum_j (C A)_ij^2 sigma_j^2) (e_k = C n_k - C A n_{k-1})."""
    A, _ = averaged_plant_matrices(scenario)
    std = scenario.disturbance.measurement.std
    if isinstance(std, float):
        return measurement_noise_error_std(std, A)
    sigma = np.asarray(std)
    return float(np.sqrt(np.mean(sigma[:3] ** 2 + (A[:3] ** 2) @ sigma ** 2)))


def build_controller(name: str, scenario: Scenario, slide: MovingSlide,
                     gains: SynthesisResult | None = None) -> Controller:
    """Controller ``name`` for ``scenario``; a static one uses ``gains`` when given (a campaign
    synthesises each distinct design once and ships it), else the scenario's cached design."""
    check_controller_name(name)
    Ts = scenario.timing.Ts
    entries = scenario.controllers
    if name in ("mpc", "mpc-tuned"):
        entry = entries.entry(name)
        if entry.model == "jacobian":
            jacobian = JacobianModel(slide)

            def linearise(y, yd, u):
                return jacobian.discrete(y, yd, u, Ts)  # exact Jacobian at (x_k, u_{k-1})
        else:
            def linearise(y, yd):
                return slide.discrete_model(y, yd, Ts)   # eqs. 37-38 at the current state
        if name == "mpc":
            return MPC(entries.mpc.settings(Ts, scenario.robot), linearise, name=name)
        nominal = entries.mpc_tuned.nominal_error_std
        if nominal == 0.0:
            # ERRATA 11: the nominal measurement noise gives the identical-settings weight
            nominal = nominal_error_std(scenario)
        return TunedMPC(entries.mpc_tuned.tuned_settings(Ts, scenario.robot, nominal), linearise, name=name)
    result = scenario_gains(scenario, name) if gains is None else gains
    return StaticFeedback(name, result.Kx, result.Kr, entries.entry(name).reference_lead,
                          torque_limit=scenario.robot.torque_limit)
