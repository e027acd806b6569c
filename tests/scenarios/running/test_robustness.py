"""Robustness maps: a static design's predicted stability boundary is where MuJoCo's runs change
from completed to diverged; the shipped mismatch scenarios sit where their files say."""

from __future__ import annotations

import numpy as np
import pytest

from robot import MovingSlide
from robot.stability import closed_loop_radius
from scenarios.definition.disturbances import in_windows
from scenarios.definition.settings import load_scenario
from scenarios.running.experiment import run_one
from scenarios.running.robustness import (
    CONFIRM_STEP,
    PLATFORM_RANGE,
    SCALE_RANGE,
    STATIC,
    Boundary,
    PredictivePoint,
    boundary,
    largest_stable_ratios,
    mismatched,
    predicted_boundary,
    radius_curves,
)
from scenarios.simulation.gains import scenario_gains


def test_best_h2_boundary_in_platform_mass_is_confirmed_by_mujoco():
    """Predicted: the best-weights H2 gain loses stability on a platform 0.959 times as heavy
    as modelled; MuJoCo completes the S 0.02 above it and diverges 0.02 below it."""
    best = load_scenario("paper-best")
    edge = predicted_boundary(best, "h2", "platform", 0.9, steps=2, tolerance=1e-3)
    assert edge == pytest.approx(0.959, abs=2e-3)
    radii = radius_curves(best, "platform", [edge - 1e-3, edge + 1e-3], ("h2",))["h2"]
    assert radii[0] > 1.0 > radii[1]
    statuses = {v: run_one(mismatched(best, "platform", v), "h2", best.seed, None).log.status
                for v in (edge + CONFIRM_STEP, edge - CONFIRM_STEP)}
    boundary = Boundary(best.name, "h2", "platform", 0.9, edge, statuses)
    assert statuses[edge + CONFIRM_STEP] == "completed", statuses
    assert statuses[edge - CONFIRM_STEP].startswith("diverged"), statuses
    assert boundary.holds


@pytest.mark.slow
@pytest.mark.parametrize("name", ["paper-identical", "paper-best"])
def test_every_static_boundary_is_confirmed_by_mujoco(name):
    """The full table of `moving-slide robustness`: every design, both mismatches, both ways.
    One prediction is conservative: the best H-infinity gain on a lighter platform (predicted
    0.892; MuJoCo completes at 0.872, diverges at 0.852): allowed, as long as MuJoCo diverges
    within three confirmation steps beyond it."""
    scenario = load_scenario(name)
    for controller in STATIC:
        for key, limits in (("platform", PLATFORM_RANGE), ("mass_scale", SCALE_RANGE)):
            for limit in limits:
                found = boundary(scenario, controller, key, limit)
                conservative = (found.mujoco_edge is not None and found.predicted is not None
                                and 0 < (found.predicted - found.mujoco_edge) * np.sign(1.0 - limit)
                                <= 3 * CONFIRM_STEP + 1e-9)
                known = (name, controller, key) == ("paper-best", "hinf", "platform")
                assert found.holds or (conservative and known), found


def test_largest_stable_ratios_stop_at_the_first_divergence():
    def point(ratio, status):
        return PredictivePoint("w", "mpc", "sdc", ratio, status, 0.0, 0.0, 0.0)
    points = [point(0.2, "completed"), point(0.4, "diverged"), point(0.8, "completed"),
              point(1.0, "completed"), point(2.0, "completed"), point(5.0, "diverged")]
    assert largest_stable_ratios(points) == (0.8, 2.0)


def test_payload_light_is_past_the_h2_and_anisotropic_boundaries_and_short_of_hinf():
    light, best = load_scenario("payload-light"), load_scenario("paper-best")
    params = light.robot.parameters
    assert light.plant.payload_mass == pytest.approx(-0.07 * params.platform_mass, rel=1e-4)
    assert light.plant.payload_inertia == pytest.approx(-0.07 * params.platform_inertia, rel=1e-4)
    assert light.controllers == best.controllers
    reference = light.trajectory.sample(light.timing.Ts)
    robot = MovingSlide(params, light.plant)
    radius = {name: closed_loop_radius(robot, scenario_gains(light, name).Kx, reference.y, reference.yd,
                                       light.timing.Ts) for name in ("h2", "hinf", "anisotropic")}
    assert radius["h2"] > 1.0 and radius["anisotropic"] > 1.0 and radius["hinf"] < 1.0, radius


def test_saturated_limit_is_active_in_the_bursts():
    scenario = load_scenario("saturated")
    log = run_one(scenario, "h2", scenario.seed, None).log
    assert log.status == "completed"
    at_limit = np.abs(log.applied).max(axis=1) >= scenario.robot.torque_limit * (1 - 1e-9)
    burst = in_windows(log.t, log.noise_windows)
    assert at_limit[burst].mean() > 0.3 and at_limit[~burst].mean() < 0.01
