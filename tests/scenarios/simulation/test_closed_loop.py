"""Every controller keeps both paper scenarios stable and tracks the S; runs are
deterministic in the seed; the recordings hold what a user opens."""

from __future__ import annotations

import dataclasses

import numpy as np
import pytest

from scenarios.definition.settings import CONTROLLERS, load_scenario
from scenarios.output.recording import read_recording_summary, read_scalar_series
from scenarios.running.experiment import run_one


@pytest.mark.parametrize("which", ["identical", "best"])
def test_every_controller_tracks_the_s(which, request):
    scenario, outcomes = request.getfixturevalue(which)
    assert list(outcomes) == list(CONTROLLERS)
    for name, outcome in outcomes.items():
        m = outcome.metrics
        assert m.status == "completed", name
        assert m.steps == 901
        # the S spans about 0.1 m; a few mm of error at most, psi below 5 mrad
        assert m.rms_position_error < 3e-3, (name, m.rms_position_error)
        assert max(m.max_error["x"], m.max_error["y"]) < 6e-3, (name, m.max_error)
        assert m.max_error["psi"] < 5e-3, (name, m.max_error)
        # at rest again at the end: the final error is small against the motion's
        final = np.abs(outcome.log.error[-1, :2]).max()
        assert final < 1e-3, (name, final)
        assert m.max_loop_violation < 1e-6, (name, m.max_loop_violation)


def test_same_seed_same_numbers_other_seed_other_noise(identical):
    scenario, outcomes = identical
    again = run_one(scenario, "anisotropic", scenario.seed, None)
    first = outcomes["anisotropic"]
    assert dataclasses.replace(again.metrics, wall_s=0.0) == dataclasses.replace(first.metrics, wall_s=0.0)
    assert np.array_equal(again.log.u, first.log.u)
    other = run_one(scenario, "anisotropic", scenario.seed + 1, None)
    noise_a = first.log.measured - np.column_stack((first.log.y, first.log.yd))
    noise_b = other.log.measured - np.column_stack((other.log.y, other.log.yd))
    assert not np.allclose(noise_a, noise_b)
    assert other.metrics.rms_error != first.metrics.rms_error


def test_a_run_records_one_row_per_step_and_a_blueprint(tmp_path):
    scenario = load_scenario("paper-identical")
    out = tmp_path / "mpc.rrd"
    outcome = run_one(scenario, "mpc", scenario.seed, out)
    summary = read_recording_summary(out)
    assert summary["has_blueprint"] and summary["complete"]
    for entity in ("error/x", "error/y", "error/psi", "torque/u1", "torque/u4", "disturbance/measurement",
                   "pose/actual/x", "pose/reference/psi", "robot/chains"):
        assert summary["rows"][entity] == outcome.metrics.steps, entity
    t, ex = read_scalar_series(out, "error/x")
    assert np.array_equal(ex, outcome.log.error[:, 0])
    assert np.allclose(t, outcome.log.t, atol=1e-8)


def test_runs_fan_out_to_worker_processes(identical):
    """A run's inputs and outputs are picklable: a worker process gives the same numbers."""
    import pickle
    from concurrent.futures import ProcessPoolExecutor

    scenario, outcomes = identical
    assert pickle.loads(pickle.dumps(scenario)) == scenario
    with ProcessPoolExecutor(max_workers=1) as pool:
        remote = pool.submit(run_one, scenario, "h2", scenario.seed, None).result()
    assert dataclasses.replace(remote.metrics, wall_s=0.0) == dataclasses.replace(
        outcomes["h2"].metrics, wall_s=0.0)
    assert np.array_equal(remote.log.u, outcomes["h2"].log.u)
