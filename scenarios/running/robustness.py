"""Robustness maps: how far the simulated robot may differ from the model the controllers use.

Static gains (h2, hinf, anisotropic): the stability boundary along two mismatches,

- ``platform``: the platform ``v`` times as heavy as modelled, in mass and yaw inertia alike (a
  payload of (v - 1) times the platform's on its centre; v < 1 is a lighter platform);
- ``mass_scale``: every link's mass and inertia times ``v``;

predicted where the spectral radius of A + B Kx (eq. 7) on the mismatched robot's averaged
model (eqs. 39-40, :mod:`robot.stability`) crosses 1 — the gain was designed on the nominal
one — and confirmed by MuJoCo runs of the scenario at the boundary -+ ``CONFIRM_STEP``: the
stable side must complete, the unstable side diverge (if it completes, runs further out find
where MuJoCo does diverge). No boundary up to the searched limit is confirmed by a run at the
limit.

Predictive controllers (mpc, mpc-tuned, with the model "sdc" of eqs. 37-38 or the exact
"jacobian"): the RMS tracking error and torque of MuJoCo runs against the platform mass
ratio, up to ``PLATFORM_RANGE``.
"""

from __future__ import annotations

import dataclasses
from collections.abc import Callable, Sequence
from dataclasses import dataclass

import numpy as np

from moving_slide.errors import BadInput
from robot import MovingSlide, PlantDifferences, averaged_model
from robot.stability import along, largest_stable, platform_scale
from scenarios.definition.settings import Scenario
from scenarios.running.experiment import run_one
from scenarios.simulation.gains import scenario_gains

STATIC = ("h2", "hinf", "anisotropic")
PREDICTIVE = ("mpc", "mpc-tuned")
MISMATCHES = ("platform", "mass_scale")
PLATFORM_RANGE = (0.1, 5.0)   # platform mass ratio searched: a tenth of it to five times it
SCALE_RANGE = (0.1, 5.0)      # mass_scale searched
CONFIRM_STEP = 0.02           # MuJoCo runs at the predicted boundary -+ this (a ratio)
OUTWARD_STEPS = 5             # if the outer run completes: further runs CONFIRM_STEP apart, outward
PREDICTIVE_RATIOS = (0.1, 0.2, 0.4, 0.6, 0.8, 0.9, 1.0, 1.5, 2.0, 3.0, 5.0)


def mismatch(scenario: Scenario, key: str) -> Callable[[float], PlantDifferences]:
    """The differences at mismatch value v for ``key`` (on top of the scenario's own)."""
    if key == "platform":
        return platform_scale(scenario.robot.parameters, scenario.plant)
    if key == "mass_scale":
        return along("mass_scale", scenario.plant)
    raise BadInput(f"mismatch {key!r}: must be one of {', '.join(MISMATCHES)}")


def mismatched(scenario: Scenario, key: str, value: float) -> Scenario:
    """The scenario whose simulated robot has mismatch ``key`` = ``value``."""
    return dataclasses.replace(scenario, plant=mismatch(scenario, key)(value))


@dataclass(frozen=True)
class Boundary:
    """A static design's stability boundary in one direction of one mismatch."""

    weights: str                 # the scenario (its weights)
    controller: str
    key: str                     # "platform" or "mass_scale"
    limit: float                 # the end of the search (from the nominal 1.0)
    predicted: float | None      # spectral radius 1 there; None: stable to the limit
    confirmed: dict[float, str]  # MuJoCo run status at the values either side (or at the limit)

    @property
    def holds(self) -> bool:
        """Whether MuJoCo agrees: completed on the stable side, diverged on the other (the first
        run outside the boundary)."""
        if self.predicted is None:
            return all(status == "completed" for status in self.confirmed.values())
        ordered = sorted(self.confirmed, key=lambda v: abs(v - 1.0))
        return (len(ordered) == 2 and self.confirmed[ordered[0]] == "completed"
                and self.confirmed[ordered[1]].startswith("diverged"))

    @property
    def mujoco_edge(self) -> float | None:
        """The first value, going outward, at which the MuJoCo run diverged (None: none did)."""
        diverged = [v for v, status in self.confirmed.items() if status.startswith("diverged")]
        return min(diverged, key=lambda v: abs(v - 1.0)) if diverged else None


def predicted_boundary(scenario: Scenario, controller: str, key: str, limit: float,
                       steps: int = 20, tolerance: float = 1e-4) -> float | None:
    """Where A + B Kx on the mismatched robot's averaged model along the scenario's S first
    reaches spectral radius 1 from the nominal robot towards ``limit`` (None: it does not)."""
    reference = scenario.trajectory.sample(scenario.timing.Ts)
    Kx = scenario_gains(scenario, controller).Kx
    return largest_stable(scenario.robot.parameters, Kx, reference.y, reference.yd, scenario.timing.Ts,
                          mismatch(scenario, key), 1.0, limit, steps=steps, tolerance=tolerance)


def boundary(scenario: Scenario, controller: str, key: str, limit: float, confirm: bool = True) -> Boundary:
    """The predicted boundary and, with ``confirm``, the MuJoCo runs either side of it."""
    edge = predicted_boundary(scenario, controller, key, limit)
    confirmed: dict[float, str] = {}

    def status(value: float) -> str:
        value = round(float(value), 6)
        confirmed[value] = run_one(mismatched(scenario, key, value), controller, scenario.seed, None).log.status
        return confirmed[value]

    if not confirm:
        return Boundary(scenario.name, controller, key, limit, edge, confirmed)
    if edge is None:
        status(limit)
    else:
        toward = np.sign(limit - 1.0)
        status(edge - toward * CONFIRM_STEP)
        for step in range(1, 1 + OUTWARD_STEPS):   # a completed outer run: find where MuJoCo diverges
            value = edge + toward * step * CONFIRM_STEP
            if (value - limit) * toward > 0 or status(value) != "completed":
                break
    return Boundary(scenario.name, controller, key, limit, edge, confirmed)


def radius_curves(scenario: Scenario, key: str, values: Sequence[float],
                  controllers: Sequence[str] = STATIC) -> dict[str, np.ndarray]:
    """Spectral radius of A + B Kx against the mismatch value, for each static design (one
    averaged model per value, shared by the designs)."""
    reference = scenario.trajectory.sample(scenario.timing.Ts)
    gains = {name: scenario_gains(scenario, name).Kx for name in controllers}
    radii = {name: np.empty(len(values)) for name in controllers}
    path = mismatch(scenario, key)
    for i, value in enumerate(values):
        A, B = averaged_model(MovingSlide(scenario.robot.parameters, path(float(value))),
                              reference.y, reference.yd, scenario.timing.Ts)
        for name, Kx in gains.items():
            radii[name][i] = np.abs(np.linalg.eigvals(A + B @ Kx)).max()
    return radii


@dataclass(frozen=True)
class PredictivePoint:
    """One MuJoCo run of a predictive controller on a platform ``ratio`` times as heavy."""

    weights: str
    controller: str
    model: str
    ratio: float
    status: str
    rms_position_error: float   # [m]
    rms_torque: float           # [N m]
    max_abs_torque: float       # [N m]


def predictive_sweep(scenario: Scenario, controller: str, model: str,
                     ratios: Sequence[float] = PREDICTIVE_RATIOS) -> list[PredictivePoint]:
    """Error and torque of ``controller`` with ``model`` ("sdc" or "jacobian") against the
    platform mass ratio."""
    entry = scenario.controllers.entry(controller)
    field = controller.replace("-", "_")
    controllers = dataclasses.replace(scenario.controllers, **{field: dataclasses.replace(entry, model=model)})
    base = dataclasses.replace(scenario, controllers=controllers)
    points = []
    for ratio in ratios:
        m = run_one(mismatched(base, "platform", float(ratio)), controller, scenario.seed, None).metrics
        points.append(PredictivePoint(scenario.name, controller, model, float(ratio), m.status,
                                      m.rms_position_error, m.rms_torque, m.max_abs_torque))
    return points


def largest_stable_ratios(points: Sequence[PredictivePoint]) -> tuple[float, float]:
    """(lightest, heaviest) platform ratio reached from 1.0 through completed runs only."""
    ordered = sorted(points, key=lambda p: p.ratio)
    nominal = next(i for i, p in enumerate(ordered) if p.ratio == 1.0)
    low = nominal
    while low > 0 and ordered[low - 1].status == "completed":
        low -= 1
    high = nominal
    while high < len(ordered) - 1 and ordered[high + 1].status == "completed":
        high += 1
    return ordered[low].ratio, ordered[high].ratio
