"""The robot a run simulates: the scenario's ``[robot]`` with its ``[plant]`` differences (the
keys of ``randomise`` drawn per seed from a stream of their own), its MuJoCo plant with the
drives' limits, and the sensing through which the controller sees its state.

The controllers and the static gains' averaged model are built from ``[robot]`` alone (the
nominal model, :mod:`scenarios.simulation.build`, :mod:`scenarios.simulation.gains`); only
the MuJoCo robot built here knows the differences.
"""

from __future__ import annotations

import math

import numpy as np

from robot import MovingSlide, MujocoPlant, PlantDifferences
from robot.sensing import DelayLine, Sensing
from scenarios.definition.settings import Scenario

PLANT_STREAM = 1
"""Spawn key of the randomise stream: ``SeedSequence(seed, spawn_key=(1,))``, the child 1 of
``SeedSequence(seed).spawn``, which the disturbance streams leave out
(:data:`scenarios.definition.disturbances.plan.SPAWN_KEYS`), so randomising the robot leaves a
seed's disturbances unchanged."""


def drawn_differences(scenario: Scenario, seed: int) -> PlantDifferences:
    """The scenario's differences with each ``randomise`` key drawn for ``seed``."""
    if not scenario.plant.randomise:
        return scenario.plant
    return scenario.plant.randomised(np.random.default_rng(np.random.SeedSequence(seed, spawn_key=(PLANT_STREAM,))))


def simulated_slide(scenario: Scenario, seed: int) -> MovingSlide:
    """The model of the robot MuJoCo simulates for ``seed`` (its MJCF is ``.mjcf``)."""
    return MovingSlide(scenario.robot.parameters, drawn_differences(scenario, seed))


def simulated_mjcf(scenario: Scenario, seed: int) -> str:
    """The MJCF of the robot a run of ``scenario`` with ``seed`` simulates, as the plant loads it."""
    return simulated_slide(scenario, seed).mjcf(scenario.timing.physics_step, scenario.timing.integrator,
                                                scenario.robot.torque_limit)


def build_plant(scenario: Scenario, slide: MovingSlide, halves: bool = False) -> MujocoPlant:
    """The MuJoCo plant of ``slide`` with the scenario's timing and drive limits; with ``halves``
    it steps half a control period at a time (the process disturbance's wrench pulse pair; the
    torque-rate limit then bounds each half-period's change)."""
    Ts = scenario.timing.Ts / 2 if halves else scenario.timing.Ts
    return MujocoPlant(slide, control_period=Ts, timestep=scenario.timing.physics_step,
                       integrator=scenario.timing.integrator, torque_limit=scenario.robot.torque_limit,
                       torque_rate_limit=scenario.robot.torque_rate_limit)


class Sensor:
    """The state the controller is given each period, before measurement noise.

    Without an encoder resolution the platform's true state (as before this option existed:
    runs stay bit-identical), with one the crank encoders' (:class:`robot.sensing.Sensing`:
    quantised angles, forward kinematics, crank rates through the Jacobian); either way
    delayed by ``sensor_delay`` whole periods.
    """

    def __init__(self, differences: PlantDifferences, slide: MovingSlide, Ts: float) -> None:
        self._encoders = None if differences.encoder_resolution is None else Sensing(
            slide.kinematics, Ts, differences.encoder_resolution, differences.sensor_delay)
        self._delay = DelayLine(differences.sensor_delay) if differences.sensor_delay else None

    def reset(self, y: np.ndarray) -> None:
        if self._encoders is not None:
            self._encoders.reset(y)
        elif self._delay is not None:
            self._delay.reset()

    def measure(self, plant: MujocoPlant, x: np.ndarray) -> np.ndarray:
        """The sensed state (6,) now, ``x`` being the plant's true state."""
        if self._encoders is not None:
            return self._encoders.measure(*plant.crank_state())
        return x if self._delay is None else self._delay.push(x)


def robot_description(scenario: Scenario, slide: MovingSlide) -> dict:
    """The simulated robot's actual parameters (JSON-ready; None: no limit / exact sensing):
    the platform as MuJoCo has it (payload folded in), the differences and the drawn values."""
    differences = slide.differences
    platform = differences.platform(scenario.robot.parameters)
    limit, rate = scenario.robot.torque_limit, scenario.robot.torque_rate_limit
    fields = ("payload_mass", "payload_inertia", "payload_offset", "mass_scale", "joint_damping",
              "joint_friction", "passive_damping", "sensor_delay", "encoder_resolution")
    return {
        "platform_mass": platform.mass, "platform_inertia": platform.izz,
        "platform_com": [platform.com, platform.com_y],
        **{name: getattr(differences, name) for name in fields},
        "payload_offset": list(differences.payload_offset),
        "torque_limit": limit if math.isfinite(limit) else None,
        "torque_rate_limit": rate if math.isfinite(rate) else None,
        "randomised": {key: getattr(differences, key) for key, _ in scenario.plant.randomise},
    }
