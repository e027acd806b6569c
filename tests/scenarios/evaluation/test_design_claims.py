"""The designs' own promises on the shipped disturbance scenarios, on MuJoCo and on the linear
plant: H2 attenuates white process noise best; the anisotropic design its own worst case;
the best design flips from H2 to H-infinity as the level a grows."""

from __future__ import annotations

import pytest

from scenarios.definition.settings import load_scenario
from scenarios.evaluation.claims import STATIC, evaluate
from scenarios.running.experiment import compare


def _design_claims(name: str) -> dict[str, dict]:
    scenario = load_scenario(name)
    outcomes = compare(scenario, scenario.seed, None, STATIC)
    claims = evaluate({n: o.metrics for n, o in outcomes.items()}, {n: o.log for n, o in outcomes.items()},
                      scenario=scenario, linear_samples=20_000)
    return {c["id"]: c for c in claims}


def test_h2_attenuates_white_process_noise_best():
    claims = _design_claims("process-white")
    claim = claims["h2-white-best"]
    assert claim["holds"] is True, claim["evidence"]
    robot, linear = claim["numbers"]["mujoco_attenuation_ratio"], claim["numbers"]["linear_power_gain"]
    for name in STATIC:  # MuJoCo's ratio is the linear power gain (901 samples: within 5 %)
        assert robot[name] == pytest.approx(linear[name], rel=0.05), name
    assert claims["anisotropic-between"]["holds"] is True


def test_anisotropic_attenuates_its_worst_case_best_and_the_ordering_flips():
    claims = _design_claims("anisotropic-worst-case")
    claim = claims["anisotropic-worst-case-best"]
    assert claim["holds"] is True, claim["evidence"]
    flip = claims["ordering-flip"]
    assert flip["holds"] is True and flip["numbers"]["best"][0] == "h2" and flip["numbers"]["best"][-1] == "hinf"
