"""The scenario's three static designs on the linear plant they were designed on (the averaged
model, eq. 7): power gains under a disturbance (``synthesis.attenuation``) and the norm curves
over the mean anisotropy level, for the claims that compare the designs' attenuation."""

from __future__ import annotations

import numpy as np

from scenarios.definition.settings import Scenario
from scenarios.simulation.gains import design_loop, model_plant, scenario_gains
from synthesis.attenuation import DESIGNS, Comparison, compare_designs
from synthesis.sysnorm import anisotropic_norm, hinf_norm


def shared_weights(scenario: Scenario) -> tuple[float, float] | None:
    """(Qy, Qu) if the three static designs share them (one plant to compare on), else None."""
    weights = {(scenario.controllers.entry(d).Qy, scenario.controllers.entry(d).Qu) for d in DESIGNS}
    return next(iter(weights)) if len(weights) == 1 else None


def linear_comparison(scenario: Scenario, disturbance: str, n_samples: int = 200_000,
                      seed: int = 0) -> Comparison:
    """The three designs' loops driven by ``disturbance`` (white, anisotropic:LEVEL or
    worst-case:DESIGN at the anisotropic design's level); the scenario's cached gains."""
    qy, qu = shared_weights(scenario)
    a = scenario.controllers.anisotropic.a
    gains = {d: scenario_gains(scenario, d).Kx for d in DESIGNS}
    return compare_designs(model_plant(scenario, qy, qu), disturbance, a, n_samples, seed, gains)


def norm_curves(scenario: Scenario, levels: np.ndarray) -> dict[str, np.ndarray]:
    """||T_D||_a of each design's loop at each level (the Riccati method, docs/theory.md)."""
    curves = {}
    for design in DESIGNS:
        loop = design_loop(scenario, design)
        hinf = hinf_norm(loop)[0]
        curves[design] = np.array([anisotropic_norm(loop, float(a), hinf).value for a in levels])
    return curves
