"""Users' paths in the simulation layer: the static gains are averaged along the scenario's
own path and cached under it; the tuned MPC asks for its setting only where it is built;
the metrics find the segment changes the reference declares."""

from __future__ import annotations

import json

import numpy as np
import pytest

from robot import MovingSlide
from scenarios.definition.reference import scenario_reference
from scenarios.definition.settings import load_scenario, scenario_from_dict
from scenarios.evaluation.metrics import TRANSITION_HALF_WIDTH_S, transition_mask
from scenarios.running.experiment import compare, run_one
from scenarios.simulation.build import build_controller
from scenarios.simulation.gains import averaged_plant_matrices, cached_design, model_plant, scenario_gains

WAYPOINTS = {"kind": "waypoints", "points": [[0.0, 0.0, 0.0], [0.03, 0.01, 0.1], [0.0, 0.03, -0.05]],
             "max_speed": 0.02, "max_angular_speed": 0.2}


def _scenario(**table):
    return scenario_from_dict({"name": "mine", "trajectory": WAYPOINTS, "disturbance": {"measurement": {"windows": [[1.0, 1.5]]}},
                               **table}, "mine.toml")


def test_the_averaged_model_is_the_mean_along_the_users_path():
    """Independently: the mean of eq. 37's A_k, B_k at the path's samples, and not the S's."""
    scenario = _scenario()
    A, B = averaged_plant_matrices(scenario)
    slide, ref = MovingSlide(scenario.robot), scenario.trajectory.sample(scenario.timing.Ts)
    pairs = [slide.discrete_model(y, yd, scenario.timing.Ts) for y, yd in zip(ref.y, ref.yd)]
    for averaged, mean in ((A, np.mean([a for a, _ in pairs], axis=0)),
                           (B, np.mean([b for _, b in pairs], axis=0))):
        # rounded to 1e-12 of the largest entry (gains.SIGNIFICANT_DIGITS: one key on every BLAS kernel)
        assert np.allclose(averaged, mean, rtol=0.0, atol=0.5e-12 * np.abs(mean).max())
    S, _ = averaged_plant_matrices(load_scenario("paper-identical"))
    assert not np.allclose(A, S, rtol=1e-6, atol=0.0)


def test_gains_are_cached_under_the_path(tmp_path, monkeypatch):
    """Two paths, two cache files; the same path again reuses its file."""
    monkeypatch.setenv("MOVING_SLIDE_CACHE", str(tmp_path))
    mine = _scenario()
    other = _scenario(trajectory={**WAYPOINTS, "points": [[0.0, 0.0, 0.0], [-0.03, 0.02, 0.0]]})
    first = scenario_gains(mine, "h2")
    files = sorted(tmp_path.iterdir())
    scenario_gains(other, "h2")
    assert len(sorted(tmp_path.iterdir())) == 2 == len(files) + 1
    again = cached_design(model_plant(mine, mine.controllers.h2.Qy, mine.controllers.h2.Qu), "h2", 0.25)
    assert np.array_equal(again.Kx, first.Kx) and len(list(tmp_path.iterdir())) == 2
    stored = json.loads(files[0].read_text())
    assert np.allclose(stored["Kx"], first.Kx)


def test_noise_free_scenarios_need_nominal_error_std_only_for_the_tuned_mpc():
    scenario = _scenario(disturbance={"measurement": {"std": 0.0, "windows": []}})
    slide = MovingSlide(scenario.robot)
    assert build_controller("h2", scenario, slide).name == "h2"
    assert build_controller("mpc", scenario, slide).name == "mpc"
    message = (r"controllers.mpc_tuned.nominal_error_std: must be given \(> 0\) for mpc-tuned when "
               r"disturbance.measurement.std is 0")
    with pytest.raises(ValueError, match=message):
        build_controller("mpc-tuned", scenario, slide)
    with pytest.raises(ValueError, match=message):
        compare(scenario, 0, None, controllers=("h2", "mpc-tuned"))   # before any run
    given = _scenario(disturbance={"measurement": {"std": 0.0, "windows": []}},
                      controllers={"mpc-tuned": {"nominal_error_std": 1e-4}})
    assert build_controller("mpc-tuned", given, slide).name == "mpc-tuned"


def test_a_noise_free_user_path_runs_and_the_metrics_see_its_waypoint():
    scenario = _scenario(disturbance={"measurement": {"std": 0.0, "windows": []}})
    outcome = run_one(scenario, "h2", 0, None)
    log = outcome.log
    assert log.status == "completed" and outcome.metrics.rms_position_error < 1e-3
    (change,) = scenario_reference(scenario).changes
    assert log.changes == (change,)
    mask = transition_mask(log)
    assert np.array_equal(mask, np.abs(log.t - change) <= TRANSITION_HALF_WIDTH_S - 1e-9)
    assert np.isfinite(outcome.metrics.transition_rms_position_error)


def test_the_builders_read_the_per_channel_measurement_std_and_the_reference_lead():
    """The tuned MPC's derived nominal std follows the measurement stream's per-channel stds
    (the rule of measurement_noise_error_std on the averaged model); a static section's
    reference_lead reaches its controller."""
    from controllers import measurement_noise_error_std

    stds = [5e-5, 5e-5, 1e-4, 2e-4, 2e-4, 4e-4]
    scenario = _scenario(disturbance={"measurement": {"std": stds, "windows": [[1.0, 1.5]]}},
                         controllers={"h2": {"reference_lead": 1}})
    slide = MovingSlide(scenario.robot)
    tuned = build_controller("mpc-tuned", scenario, slide)
    A, _ = averaged_plant_matrices(scenario)
    assert tuned.nominal_error_std == measurement_noise_error_std(tuple(stds), A)
    assert tuned.nominal_error_std != measurement_noise_error_std(5e-5, A)
    assert build_controller("h2", scenario, slide).horizon == 1       # acts on r_{k+1}
    assert build_controller("hinf", scenario, slide).horizon == 0     # eq. 5's r_k
    with pytest.raises(ValueError, match=r"reference_lead: must be 0 .* got 2"):
        _scenario(controllers={"h2": {"reference_lead": 2}})
