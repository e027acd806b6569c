"""The simulated robot is not the model: the MuJoCo robot carries the [plant] differences while
the controllers and the averaged model keep the nominal robot; the state passes through the
encoders and the delay; randomised keys come from their own stream; drives saturate."""

from __future__ import annotations

import json

import mujoco
import numpy as np
import pytest
from rerun.chunk import RrdReader

from robot import MovingSlide
from robot.sensing import crank_jacobian
from scenarios.cli.main import main
from scenarios.definition.disturbances import in_windows
from scenarios.definition.reference import scenario_reference
from scenarios.definition.settings import load_scenario, scenario_from_dict
from scenarios.evaluation.metrics import run_metrics
from scenarios.output.recording import META
from scenarios.output.report import outcome_json
from scenarios.running.experiment import run_one
from scenarios.simulation.build import build_controller
from scenarios.simulation.gains import averaged_plant_matrices, scenario_gains
from scenarios.simulation.loop import simulate
from scenarios.simulation.robot import drawn_differences, simulated_mjcf

SHORT = {"trajectory": {"rest": 0.25, "motion": 4.0, "ramp": 1.0},
         "disturbance": {"measurement": {"windows": [[1.5, 2.5]]}}}


def short(name: str = "short", **tables) -> object:
    """A 4.5 s scenario (450 steps) with one noise burst, plus ``tables``."""
    return scenario_from_dict({"name": name, **SHORT, **tables}, f"{name}.toml")


def quiet(**tables) -> object:
    """Without measurement noise: the measured state is exactly the sensed one."""
    return short(disturbance={"measurement": {"std": 0.0, "windows": []}},
                 controllers={"mpc-tuned": {"nominal_error_std": 7e-5}}, **tables)


def run(scenario, controller: str, seed: int = 1):
    slide = MovingSlide(scenario.robot.parameters)
    return simulate(scenario, build_controller(controller, scenario, slide), seed, slide,
                    scenario_reference(scenario))


def test_controllers_and_averaged_model_keep_the_nominal_robot():
    nominal, heavy = short(), short(plant={"payload_mass": 1.0, "mass_scale": 1.2})
    assert np.array_equal(averaged_plant_matrices(heavy)[0], averaged_plant_matrices(nominal)[0])
    assert np.array_equal(scenario_gains(heavy, "h2").Kx, scenario_gains(nominal, "h2").Kx)
    masses = {}
    for key, scenario in (("nominal", nominal), ("heavy", heavy)):
        model = mujoco.MjModel.from_xml_string(simulated_mjcf(scenario, 1))
        masses[key] = float(np.sum(model.body_mass))
        assert model.opt.integrator == mujoco.mjtIntegrator.mjINT_RK4   # what the runs use
    assert masses["heavy"] == pytest.approx(1.2 * masses["nominal"] + 1.0, rel=1e-12)
    log = run(heavy, "h2")
    assert log.status == "completed" and log.robot["platform_mass"] == pytest.approx(1.2 * 2.583 + 1.0)


def test_measured_state_lags_by_the_sensor_delay():
    for delay, name in ((1, "mpc-tuned"), (3, "h2")):
        log = run(quiet(plant={"sensor_delay": delay}), name)
        x = np.column_stack((log.y, log.yd))
        assert np.array_equal(log.measured[delay:], x[:-delay])
        assert np.array_equal(log.measured[:delay], np.repeat(x[:1], delay, axis=0))
    assert run(quiet(plant={"sensor_delay": 1}), "mpc-tuned").status == "completed"


def test_one_period_of_delay_destabilises_the_h2_gain_as_predicted():
    """x_{k+1} = A x_k + B Kx x_{k-1} on the averaged model: spectral radius > 1 (1.5 at the
    identical weights); MuJoCo diverges with the delay and tracks without it."""
    scenario = quiet(plant={"sensor_delay": 1})
    A, B = averaged_plant_matrices(scenario)
    Kx = scenario_gains(scenario, "h2").Kx
    delayed = np.block([[A, B @ Kx], [np.eye(6), np.zeros((6, 6))]])
    assert np.abs(np.linalg.eigvals(A + B @ Kx)).max() < 1.0 < np.abs(np.linalg.eigvals(delayed)).max()
    assert run(scenario, "h2").status.startswith("diverged")
    assert run(quiet(), "h2").status == "completed"


def test_encoders_quantise_within_the_jacobian_bound():
    resolution = 2e-4
    log = run(quiet(plant={"encoder_resolution": resolution}), "anisotropic")
    assert log.status == "completed"
    slide = MovingSlide()
    error = np.abs(log.measured[:, :3] - log.y).max(axis=1)
    # |dy| <= ||J^+||_2 ||dtheta||_2 <= ||J^+||_2 * 2 * resolution / 2 (4 angles, each off by <= res / 2)
    bound = np.array([np.linalg.norm(np.linalg.pinv(crank_jacobian(slide.kinematics, y)), 2) * resolution
                      for y in log.y])
    assert np.all(error <= bound * (1 + 1e-6)) and error.max() > 0.05 * bound.max()


def test_randomised_keys_come_from_their_own_stream():
    spread, value = 0.4, 0.6
    scenario = short(plant={"payload_mass": value, "randomise": {"payload_mass": spread}})
    draws = np.array([drawn_differences(scenario, seed).payload_mass for seed in range(2000)])
    assert drawn_differences(scenario, 5) == drawn_differences(scenario, 5)
    assert np.all(np.abs(draws - value) <= spread * value)
    # U(v (1 - s), v (1 + s)): mean v, std v s / sqrt(3); 2000 draws: 4 standard errors
    assert abs(draws.mean() - value) < 4 * value * spread / np.sqrt(3) / np.sqrt(draws.size)
    assert draws.std() == pytest.approx(value * spread / np.sqrt(3), rel=0.06)
    log, plain = run(scenario, "h2", seed=7), run(short(plant={"payload_mass": value}), "h2", seed=7)
    assert log.robot["randomised"] == {"payload_mass": drawn_differences(scenario, 7).payload_mass}
    assert log.robot["payload_mass"] == log.robot["randomised"]["payload_mass"] != value
    noise = log.measured - np.column_stack((log.y, log.yd))      # the seed's noise, unchanged
    assert np.allclose(noise, plain.measured - np.column_stack((plain.y, plain.yd)), rtol=0, atol=1e-16)


def test_drives_saturate_at_the_torque_limit():
    limit = 0.25
    scenario = short(robot={"torque_limit": limit}, controllers={"mpc-tuned": {"constrained": True}})
    for name in ("mpc", "mpc-tuned", "hinf"):
        log = run(scenario, name)
        assert log.status == "completed", name
        assert np.abs(log.applied).max() <= limit * (1 + 1e-12), name
        assert np.allclose(log.applied, np.clip(log.u, -limit, limit), rtol=0, atol=1e-12), name
        at_limit = np.abs(log.applied).max(axis=1) >= limit * (1 - 1e-9)
        metrics = run_metrics(log)
        assert metrics.saturated_fraction == at_limit.mean(), name
        assert metrics.max_abs_torque == np.abs(log.applied).max(), name
        if name != "mpc-tuned":         # the tuned MPC's torques stay below (0.20 N m here)
            burst = in_windows(log.t, log.noise_windows)
            assert at_limit[burst].mean() > at_limit[~burst].mean(), name  # the bursts drive into the limit
            assert metrics.max_abs_torque == pytest.approx(limit) and metrics.saturation_bursts > 0, name
        if name == "mpc":               # unconstrained: commands beyond the limit, MuJoCo clamps
            assert np.abs(log.u).max() > limit
        else:                           # constrained QP / static clip: never beyond it
            assert np.abs(log.u).max() <= limit * (1 + 1e-12), name
    nominal = run(short(), "hinf")
    assert np.array_equal(nominal.applied, nominal.u) and run_metrics(nominal).saturated_fraction == 0.0


def test_json_and_recording_state_the_simulated_robot(tmp_path):
    scenario = short(robot={"torque_limit": 0.3}, plant={"payload_mass": 0.4, "joint_friction": 0.005,
                                                         "randomise": {"payload_mass": 0.1}})
    outcome = run_one(scenario, "h2", 2, tmp_path / "r.rrd")
    entry = json.loads(json.dumps(outcome_json(outcome)))
    assert {"max_abs_torque", "saturated_fraction", "saturation_bursts", "longest_saturation_s"} <= set(entry)
    robot = entry["simulated_robot"]
    assert robot["torque_limit"] == 0.3 and robot["joint_friction"] == 0.005
    assert robot["payload_mass"] == robot["randomised"]["payload_mass"] == drawn_differences(scenario, 2).payload_mass
    chunk = next(c for c in RrdReader(tmp_path / "r.rrd").stream() if c.entity_path == f"/{META}")
    (text,) = chunk.to_record_batch().column("TextDocument:text")[0].as_py()
    assert f"| simulated robot: payload_mass | {robot['payload_mass']!r} |" in text
    assert "| simulated robot: torque_limit | 0.3 |" in text


def test_model_command_writes_the_scenarios_simulated_robot(tmp_path):
    out = tmp_path / "heavy.xml"
    assert main(["model", "--scenario", "payload-heavy", "--mjcf", str(out)]) == 0
    text = out.read_text()
    assert 'name="payload"' in text and 'integrator="RK4"' in text and 'frictionloss="0.01"' in text
    heavy = mujoco.MjModel.from_xml_string(text)
    nominal = mujoco.MjModel.from_xml_string(simulated_mjcf(load_scenario("paper-identical"), 1))
    assert np.sum(heavy.body_mass) - np.sum(nominal.body_mass) == pytest.approx(1.2915, rel=1e-12)
