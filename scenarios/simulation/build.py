"""The controllers of a scenario, by name, as registered in :mod:`controllers.registry`:
mpc, mpc-tuned (both re-linearising the Pinocchio model every step: eqs. 37-38, or the exact
discrete Jacobian with model = "jacobian"; constrained to the drives' limits if asked) and one
static gain per synthesis method (h2, hinf, anisotropic; clipped at the drives' torque limit).
All of them know the nominal robot ``[robot]`` only."""

from __future__ import annotations

from typing import TYPE_CHECKING

from controllers import Controller
from controllers.registry import CONTROLLERS
from controllers.sections import StaticEntry
from controllers.tuned_mpc import measurement_noise_error_std
from moving_slide.errors import BadInput
from robot import MovingSlide
from scenarios.definition.settings import Scenario
from scenarios.definition.tables import did_you_mean
from scenarios.simulation.gains import averaged_plant_matrices, scenario_gains

if TYPE_CHECKING:  # annotations only
    from synthesis.result import SynthesisResult


def check_controller_name(name: str) -> str:
    if name not in CONTROLLERS:
        raise BadInput(f"controller {name!r} is unknown{did_you_mean(name, CONTROLLERS)}; "
                       f"allowed: {', '.join(CONTROLLERS)}")
    return name


def check_buildable(name: str, scenario: Scenario) -> str:
    """BadInput before any work if the scenario lacks a setting this controller needs: the
    tuned MPC's nominal prediction-error std comes from the measurement noise unless given."""
    check_controller_name(name)
    if (name == "mpc-tuned" and scenario.controllers.mpc_tuned.nominal_error_std is None
            and not scenario.disturbance.measurement.active):
        raise BadInput("controllers.mpc_tuned.nominal_error_std: must be given (> 0) for mpc-tuned "
                       "when disturbance.measurement.std is 0 (nothing to derive it from)")
    return name


def nominal_error_std(scenario: Scenario) -> float:
    """The tuned MPC's nominal prediction-error std as its builder derives it when
    ``nominal_error_std`` is None: from the measurement noise through the averaged model
    (ERRATA 11; one std for every state or one per state)."""
    A, _ = averaged_plant_matrices(scenario)
    return measurement_noise_error_std(scenario.disturbance.measurement.std, A)


class ScenarioContext:
    """What a controller's builder needs (``controllers.builders.BuildContext``), from a
    scenario and its robot model; ``gains``: a static design the caller already has.
    ``measurement_std`` is the measurement stream's nominal std: one number, or one per
    measured state."""

    def __init__(self, scenario: Scenario, slide: MovingSlide,
                 gains: SynthesisResult | None = None) -> None:
        self.scenario, self.slide, self.gains = scenario, slide, gains
        self.Ts = scenario.timing.Ts
        self.measurement_std = scenario.disturbance.measurement.std
        self.torque_limit = scenario.robot.torque_limit

    def linearise(self, model: str = "sdc"):
        slide, Ts = self.slide, self.Ts
        if model == "jacobian":
            from robot.jacobian import JacobianModel
            jacobian = JacobianModel(slide)

            def affine(y, yd, u):
                return jacobian.discrete(y, yd, u, Ts)   # exact Jacobians at (x_k, u_{k-1})
            return affine

        def linearise(y, yd):
            return slide.discrete_model(y, yd, Ts)   # eqs. 37-38 at the current state
        return linearise

    def averaged_model(self):
        return averaged_plant_matrices(self.scenario)

    def static_gain(self, method: str, settings: StaticEntry):
        return scenario_gains(self.scenario, method) if self.gains is None else self.gains


def build_controller(name: str, scenario: Scenario, slide: MovingSlide,
                     gains: SynthesisResult | None = None) -> Controller:
    """Controller ``name`` with the scenario's settings for it; a static one uses ``gains``
    when given (a campaign synthesises each distinct design once and ships it), else the
    scenario's cached design."""
    registration = CONTROLLERS[check_buildable(name, scenario)]
    build = registration.builder()
    return build(name, scenario.controllers.entry(name), ScenarioContext(scenario, slide, gains))
