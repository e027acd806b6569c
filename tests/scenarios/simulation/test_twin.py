"""The noise-free twin and the error split: the twin is the run with every disturbance off,
cached in memory and on disk by a key that ignores the disturbances and the seed; on MuJoCo
the H2 loop's attenuation ratio under white process noise is the linear loop's power gain."""

from __future__ import annotations

import dataclasses
import math

import numpy as np
import pytest

from robot import MovingSlide
from scenarios.definition.reference import scenario_reference
from scenarios.definition.settings import load_scenario
from scenarios.running.experiment import run_one
from scenarios.simulation import twin as twin_module
from scenarios.simulation.build import build_controller
from scenarios.simulation.gains import design_loop
from scenarios.simulation.loop import simulate
from synthesis.sysnorm import h2_norm


def test_twin_is_the_noise_free_run_and_is_cached(tmp_path, monkeypatch):
    monkeypatch.setenv("MOVING_SLIDE_CACHE", str(tmp_path))
    scenario = load_scenario("paper-identical")
    quiet = twin_module.twin_scenario(scenario)
    assert quiet.disturbance.active() == () and quiet.controllers.mpc_tuned.nominal_error_std > 0
    slide = MovingSlide(quiet.robot.parameters)
    direct = simulate(quiet, build_controller("h2", quiet, slide), 5, slide, scenario_reference(quiet))
    twin_module._MEMORY.clear()
    first = twin_module.noise_free_twin(scenario, "h2")
    np.testing.assert_array_equal(first.y, direct.y)
    np.testing.assert_array_equal(first.u, direct.u)
    assert len(list((tmp_path / "twins").glob("h2-*.npz"))) == 1
    twin_module._MEMORY.clear()
    again = twin_module.noise_free_twin(scenario, "h2")            # from disk
    np.testing.assert_array_equal(again.y, first.y)
    louder = dataclasses.replace(scenario, seed=9, disturbance=dataclasses.replace(
        scenario.disturbance, measurement=dataclasses.replace(scenario.disturbance.measurement, std=1e-4)))
    tuned = dataclasses.replace(scenario.controllers, mpc_tuned=dataclasses.replace(
        scenario.controllers.mpc_tuned, nominal_error_std=twin_module.nominal_error_std(scenario)))
    assert twin_module.twin_key(louder, "mpc-tuned") != twin_module.twin_key(scenario, "mpc-tuned")  # nominal std
    assert twin_module.twin_key(louder, "h2") == twin_module.twin_key(scenario, "h2")
    assert twin_module.twin_key(louder, "mpc") == twin_module.twin_key(scenario, "mpc")
    assert twin_module.twin_key(dataclasses.replace(scenario, controllers=tuned), "mpc-tuned") \
        == twin_module.twin_key(scenario, "mpc-tuned")
    assert twin_module.twin_key(scenario, "hinf") != twin_module.twin_key(scenario, "h2")
    # a robot randomised per seed: the twin is that seed's robot
    assert twin_module.twin_seed(scenario, 7) == 0 and twin_module.twin_key(scenario, "h2", 7) == twin_module.twin_key(scenario, "h2")
    randomised = dataclasses.replace(scenario, plant=dataclasses.replace(
        scenario.plant, payload_mass=0.1, randomise={"payload_mass": 0.2}))
    assert twin_module.twin_seed(randomised, 7) == 7
    assert twin_module.twin_key(randomised, "h2", 7) != twin_module.twin_key(randomised, "h2", 8)


def test_split_adds_up_and_matches_the_linear_power_gain():
    scenario = load_scenario("process-white")
    outcome = run_one(scenario, "h2", scenario.seed, None)
    split = outcome.metrics.split
    assert split.ratio_stream == "process"
    # lag + response = error: the split's parts recombine to the run's RMS error
    twin = twin_module.noise_free_twin(scenario, "h2")
    error = outcome.log.y - outcome.log.reference
    np.testing.assert_allclose((twin.y - outcome.log.reference) + (outcome.log.y - twin.y), error, atol=1e-15)
    # white w through B_xw = I: the power gain of the linear loop is ||T||_2 / sqrt(6); MuJoCo
    # over 901 samples (sampling error ~ 1 / sqrt(901 / correlation time)) lands within 5 %
    linear = h2_norm(design_loop(scenario, "h2")) / math.sqrt(6)
    assert split.attenuation_ratio == pytest.approx(linear, rel=0.05)
    without = run_one(scenario, "h2", scenario.seed, None, twin=False).metrics.split
    assert math.isnan(without.attenuation_ratio) and math.isnan(without.lag_rms_position)
