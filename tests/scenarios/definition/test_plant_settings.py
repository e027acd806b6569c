"""[plant], [robot] torque limits and the MPC options in scenario files: each bad value is one
line naming the key; the torque a reference needs is computed and checked against MuJoCo."""

from __future__ import annotations

import dataclasses
import math

import mujoco
import numpy as np
import pytest

from robot import MovingSlide, PlantDifferences, SlideParameters
from scenarios.definition.effort import drive_torques, least_largest, needed_torque
from scenarios.definition.settings import load_scenario, scenario_from_dict
from scenarios.definition.trajectory import STrajectory


@pytest.mark.parametrize(
    ("table", "message"),
    [
        ({"plant": {"payload_mass": -3.0}},
         r"plant: payload_mass = -3.0: the platform's mass would be 2.583 \+ -3 = -0.417 kg, must be > 0"),
        ({"plant": {"payload_inertia": -0.005}}, r"plant: payload_inertia = -0.005: .*yaw inertia.*must be > 0"),
        ({"plant": {"payload_mass": -2.0, "randomise": {"payload_mass": 0.5}}},
         r"plant.randomise: \{'payload_mass': 0.5\} can draw payload_mass = -3: payload_mass = -3.0"),
        ({"plant": {"sensor_delay": 95}}, r"plant.sensor_delay = 95: 0.95 s of delay, allowed <= 90 control periods"),
        ({"plant": {"encoder_resolution": 0.0}}, r"plant: encoder_resolution = 0.0: must lie in \(0.0"),
        ({"plant": {"encoder_resolution": -1e-4}}, r"plant: encoder_resolution = -0.0001: must lie in"),
        ({"plant": {"randomise": {"payload_mass": 1.0}}},
         r"plant: randomise.payload_mass = 1.0: must lie in \[0.0, 1.0\)"),
        ({"plant": {"randomise": {"mass_scale": -0.1}}},
         r"plant: randomise.mass_scale = -0.1: must lie in \[0.0, 1.0\)"),
        ({"plant": {"randomise": {"sensor_delay": 0.1}}}, r"randomise key 'sensor_delay': must be one of"),
        ({"plant": {"mass_scale": 0.0}}, r"plant: mass_scale = 0.0: must lie in \(0.0"),
        ({"plant": {"joint_friction": -0.1}}, r"plant: joint_friction = -0.1: must lie in \[0.0"),
        ({"plant": {"payload_mas": 1.0}}, r"plant.payload_mas: unknown key \(did you mean 'payload_mass'\?\)"),
        ({"robot": {"torque_limit": -1.0}}, r"robot: torque_limit: must be a finite number > 0"),
        ({"robot": {"torque_limit": math.inf}}, r"robot.torque_limit: must be finite"),
        ({"robot": {"torque_limit": 0.01}},
         r"robot.torque_limit = 0.01: the reference needs 0.0197\d N m .*allowed >= 0.0197\d N m"),
        ({"robot": {"torque_rate_limit": 0.0}}, r"robot: torque_rate_limit: must be a finite number > 0"),
        ({"controllers": {"mpc": {"constrained": True}}},
         r"controllers.mpc.constrained = true: needs robot.torque_limit or robot.torque_rate_limit"),
        ({"controllers": {"mpc-tuned": {"constrained": True}}}, r"controllers.mpc-tuned.constrained = true: needs"),
        ({"controllers": {"mpc": {"model": "exact"}}},
         r"controllers.mpc: MPCSettings.model = 'exact': must be one of \['sdc', 'jacobian'\]"),
        ({"controllers": {"mpc-tuned": {"model": "sdc2"}}},
         r"controllers.mpc_tuned: MPCSettings.model = 'sdc2': must be one of"),
    ],
)
def test_bad_plant_and_drive_keys_are_one_line_naming_the_key(table, message):
    with pytest.raises(ValueError, match=message):
        scenario_from_dict({"name": "bad", **table}, "bad.toml")


def test_plant_keys_load_and_default_to_no_difference():
    assert load_scenario("paper-identical").plant == PlantDifferences()
    s = scenario_from_dict({"name": "ok", "robot": {"torque_limit": 0.3, "torque_rate_limit": 20.0},
                            "plant": {"payload_mass": 0.5, "payload_offset": [0.01, 0.0], "sensor_delay": 2,
                                      "encoder_resolution": 1e-4, "randomise": {"payload_mass": 0.2}},
                            "controllers": {"mpc": {"constrained": True, "model": "jacobian"}}}, "ok.toml")
    assert s.plant.payload_offset == (0.01, 0.0) and dict(s.plant.randomise) == {"payload_mass": 0.2}
    assert s.robot.parameters == SlideParameters()        # the shared set, limits aside
    mpc = s.controllers.mpc  # the drives' limits reach a constrained section from [robot]
    assert mpc.constrained and mpc.model == "jacobian"
    assert mpc.torque_limit == (0.3,) * 4 and mpc.torque_rate_limit == (20.0,) * 4
    unconstrained = s.controllers.mpc_tuned
    assert unconstrained.torque_limit is None and not unconstrained.constrained


def test_reach_is_checked_with_the_scenarios_robot():
    """An S the default robot passes too close to a singularity is fine for a robot that
    accepts a smaller margin, and the other way round."""
    near = {"centre_x": 0.068}
    with pytest.raises(ValueError, match=r"trajectory: s trajectory at t = .* \(segment 'arc 1'\), pose .*allowed >= 0.2"):
        scenario_from_dict({"name": "x", "trajectory": near}, "x.toml")
    scenario_from_dict({"name": "x", "trajectory": near, "robot": {"min_margin": 0.1}}, "x.toml")
    with pytest.raises(ValueError, match=r"trajectory: .*allowed >= 0.9"):
        scenario_from_dict({"name": "x", "robot": {"min_margin": 0.9}}, "x.toml")


def test_least_largest_matches_a_dense_search():
    rng = np.random.default_rng(4)
    u, n = rng.standard_normal((30, 4)), rng.standard_normal((30, 4))
    t = np.linspace(-20.0, 20.0, 40001)          # step 1e-3: the dense minimum is within |n| 5e-4
    dense = np.array([np.abs(ui[None] + t[:, None] * ni[None]).max(axis=1).min() for ui, ni in zip(u, n)])
    exact = least_largest(u, n)
    assert np.all(exact <= dense + 1e-12) and np.allclose(exact, dense, atol=2e-3)


def test_needed_torques_give_the_reference_acceleration_in_mujoco():
    """MuJoCo (payload body, joint damping), at reference samples with the torques of
    drive_torques (and with an internal force added), accelerates the platform as the
    reference does: an independent check of eq. 36 solved for u."""
    differences = PlantDifferences(payload_mass=0.8, payload_inertia=1e-3, payload_offset=(0.01, -0.005),
                                   joint_damping=0.02, passive_damping=0.01)
    reference = STrajectory().sample(0.01)
    rows = np.arange(100, 801, 50)
    samples = dataclasses.replace(reference, t=reference.t[rows], y=reference.y[rows],
                                  yd=reference.yd[rows], ydd=reference.ydd[rows])
    u, n = drive_torques(SlideParameters(), differences, samples)
    slide = MovingSlide(SlideParameters(), differences)
    model = mujoco.MjModel.from_xml_string(slide.mjcf())
    data = mujoco.MjData(model)
    scale = np.abs(samples.ydd).max()
    for k in range(rows.size):
        for extra in (0.0, 0.01):          # 0.01 N m of internal force: soft loops give way 3e-5
            data.qpos[:] = slide.inverse_kinematics(samples.y[k])
            data.qvel[:] = slide.joint_velocities(samples.y[k], samples.yd[k])
            data.ctrl[:] = u[k] + extra * n[k]
            mujoco.mj_forward(model, data)
            # 7e-5 measured; 0.75 without damping
            assert np.allclose(data.qacc[:3], samples.ydd[k], atol=5e-4 * scale), (k, extra)
    need = needed_torque(SlideParameters(), differences, samples)
    assert np.all(need <= np.abs(u).max(axis=1) + 1e-15) and need.max() > 0.0
