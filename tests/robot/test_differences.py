"""The mismatched robot: PlantDifferences reach MuJoCo and the Pinocchio model alike, and the
model of the mismatched robot is MuJoCo's mismatched robot (payload off-centre included)."""

import dataclasses
import pickle

import mujoco
import numpy as np
import pytest
from helpers import joint_space_errors

from robot import MovingSlide, MujocoPlant, PlantDifferences, SlideParameters
from robot.kinematics import CRANKS, ELBOWS
from robot.mjcf import build_mjcf

OFF_CENTRE = PlantDifferences(payload_mass=0.8, payload_inertia=1e-3, payload_offset=(0.02, -0.015),
                              mass_scale=1.1)
LIGHTER = PlantDifferences(payload_mass=-0.3, payload_inertia=-5e-4, payload_offset=(0.01, 0.005))


def _qacc(plant, y, yd, u):
    plant.reset(y, yd)
    plant.data.ctrl[:] = u
    mujoco.mj_forward(plant.model, plant.data)
    return plant.data.qacc[:3].copy()


@pytest.mark.parametrize("differences", [OFF_CENTRE, LIGHTER], ids=["payload", "lighter"])
def test_mismatched_model_has_mujocos_mass_matrix_and_bias(differences, random_states):
    slide = MovingSlide(differences=differences)
    plant = MujocoPlant(slide)
    m = plant.model
    assert ("payload" in [m.body(i).name for i in range(m.nbody)]) == differences.payload_is_body
    worst_mass, worst_bias = joint_space_errors(slide, plant, random_states[:20], seed=2)
    assert worst_mass <= 1e-13
    assert worst_bias <= 1e-13


def test_mismatched_model_has_mujocos_accelerations_and_the_nominal_does_not(slide, random_states):
    """Platform accelerations f + g u of the mismatched model against MuJoCo's mismatched robot,
    as tests/robot/test_slide.py does for the nominal one; the nominal model misses by far more."""
    mismatched = MovingSlide(differences=OFF_CENTRE)
    plant = MujocoPlant(mismatched)
    rng = np.random.default_rng(3)
    errors, nominal_errors = [], []
    for y, yd in random_states[:100]:
        u = rng.uniform(-1.0, 1.0, 4)
        measured = _qacc(plant, y, yd, u)
        for model, out in ((mismatched, errors), (slide, nominal_errors)):
            f, g = model.dynamics(y, yd)
            out.append(np.linalg.norm(measured - f - g @ u) / np.linalg.norm(measured))
    assert np.median(errors) <= 1e-4
    assert np.max(errors) <= 1e-3
    assert np.median(nominal_errors) >= 100 * np.median(errors)


def test_payload_is_folded_by_the_parallel_axis_theorem():
    params = SlideParameters()
    link = OFF_CENTRE.platform(params)
    scaled = OFF_CENTRE.scaled(params)
    m0, i0, mp = scaled.platform_mass, scaled.platform_inertia, OFF_CENTRE.payload_mass
    r = np.array(OFF_CENTRE.payload_offset)
    com = np.array([link.com, link.com_y])
    assert link.mass == pytest.approx(m0 + mp, rel=1e-15)
    assert np.allclose(com, mp * r / (m0 + mp), rtol=1e-15)
    # about the combined centre: each part's own inertia plus its mass times its squared distance
    expected = i0 + m0 * com @ com + OFF_CENTRE.payload_inertia + mp * (r - com) @ (r - com)
    assert link.izz == pytest.approx(expected, rel=1e-13)


def test_mass_scale_equals_scaled_parameters():
    params = SlideParameters()
    scaled = dataclasses.replace(params, crank_mass=0.33, rotor_inertia=2.2e-4, distal_mass=0.22,
                                 platform_mass=params.platform_mass * 1.1,
                                 platform_inertia=params.platform_inertia * 1.1)
    y, yd = np.array([0.01, -0.01, 0.02]), np.array([0.05, 0.02, -0.1])
    direct = MovingSlide(scaled).dynamics(y, yd)
    through = MovingSlide(params, PlantDifferences(mass_scale=1.1)).dynamics(y, yd)
    for a, b in zip(direct, through):
        assert np.allclose(a, b, rtol=1e-12, atol=1e-14)


def test_no_differences_is_the_nominal_robot(slide):
    assert MovingSlide(differences=PlantDifferences()).mjcf() == slide.mjcf()
    assert PlantDifferences().is_none and not OFF_CENTRE.is_none


def test_damping_force_is_minus_damping_times_joint_rates(random_states):
    d = PlantDifferences(joint_damping=0.03, passive_damping=0.007)
    plant = MujocoPlant(MovingSlide(differences=d))
    y, yd = random_states[0]
    plant.reset(y, yd)
    qvel = plant.data.qvel.copy()
    assert np.allclose(plant.data.qfrc_damper[CRANKS], -0.03 * qvel[CRANKS], rtol=1e-14, atol=0)
    assert np.allclose(plant.data.qfrc_damper[ELBOWS], -0.007 * qvel[ELBOWS], rtol=1e-14, atol=0)
    assert np.all(plant.data.qfrc_damper[:3] == 0.0)
    assert np.abs(qvel[CRANKS]).min() > 1e-3                   # the test sees real rates


def test_torque_below_frictionloss_holds_the_robot_at_rest():
    """Each drive's torque below its frictionloss: the friction of the drives alone can balance
    it, so the robot stays put; without friction the same torques move it."""
    torque = 0.05 * np.array([1.0, -0.7, 0.4, 0.9])
    moved = {}
    for friction in (0.06, 0.0):
        plant = MujocoPlant(MovingSlide(differences=PlantDifferences(joint_friction=friction)), integrator="rk4")
        plant.reset(np.zeros(3), np.zeros(3))
        for _ in range(50):
            plant.step(torque)
        moved[friction] = np.abs(plant.state()[0]).max()
    assert moved[0.06] <= 1e-5          # m or rad over 0.5 s (a soft constraint, as stiff as the loops)
    assert moved[0.0] >= 1e3 * max(moved[0.06], 1e-9)


@pytest.mark.parametrize(("changes", "message"), [
    ({"payload_mass": -200.0}, r"payload_mass = -200.0: must lie in \[-100.0, 100.0\]"),
    ({"payload_inertia": float("nan")}, r"payload_inertia = nan: must lie in"),
    ({"payload_offset": (0.0, 0.7)}, r"payload_offset\[1\] = 0.7: must lie in \[-0.5, 0.5\]"),
    ({"payload_offset": (0.0,)}, r"payload_offset = \(0.0,\): must be \[x, y\]"),
    ({"mass_scale": 0.0}, r"mass_scale = 0.0: must lie in \(0.0, 10.0\]"),
    ({"joint_damping": -1.0}, r"joint_damping = -1.0: must lie in \[0.0, 100.0\]"),
    ({"joint_friction": -0.1}, r"joint_friction = -0.1: must lie in"),
    ({"passive_damping": 1e3}, r"passive_damping = 1000.0: must lie in"),
    ({"sensor_delay": 1.5}, r"sensor_delay = 1.5: must be a whole number"),
    ({"sensor_delay": -1}, r"sensor_delay = -1: must lie in \[0, 100\]"),
    ({"encoder_resolution": 0.0}, r"encoder_resolution = 0.0: must lie in \(0.0, 0.1\]"),
    ({"randomise": {"mass_scale": 1.0}}, r"randomise.mass_scale = 1.0: must lie in \[0.0, 1.0\)"),
    ({"randomise": {"sensor_delay": 0.1}}, r"randomise key 'sensor_delay': must be one of"),
    ({"randomise": {"mass_scale": "5 %"}}, r"randomise.mass_scale = '5 %': must be a number in \[0.0, 1.0\)"),
    ({"randomise": 0.2}, r"randomise = 0.2: must be a table of key = spread"),
])
def test_bad_differences_are_rejected(changes, message):
    with pytest.raises(ValueError, match=message):
        PlantDifferences(**changes)


@pytest.mark.parametrize(("differences", "message"), [
    (PlantDifferences(payload_mass=-3.0), r"payload_mass = -3.0: the platform's mass would be 2.583 \+ -3 "),
    (PlantDifferences(payload_inertia=-0.01), r"payload_inertia = -0.01: the platform's yaw inertia"),
])
def test_non_physical_robot_names_the_key(differences, message):
    with pytest.raises(ValueError, match=message):
        MovingSlide(differences=differences)
    with pytest.raises(ValueError, match=message):
        build_mjcf(SlideParameters(), differences=differences)


def test_randomised_draws_within_spreads_and_reproducibly():
    d = PlantDifferences(payload_mass=1.0, mass_scale=1.0, joint_friction=0.02,
                         randomise={"payload_mass": 0.2, "mass_scale": 0.05, "joint_friction": 0.5})
    draws = [d.randomised(np.random.default_rng(seed)) for seed in range(200)]
    masses = np.array([x.payload_mass for x in draws])
    scales = np.array([x.mass_scale for x in draws])
    assert 0.8 <= masses.min() and masses.max() <= 1.2 and masses.std() > 0.05
    assert 0.95 <= scales.min() and scales.max() <= 1.05
    assert all(not x.randomise for x in draws)
    assert d.randomised(np.random.default_rng(4)) == d.randomised(np.random.default_rng(4))
    assert draws[0].payload_offset == d.payload_offset and draws[0].sensor_delay == d.sensor_delay
    assert pickle.loads(pickle.dumps(d)) == d and hash(d) == hash(PlantDifferences(**{
        **{f.name: getattr(d, f.name) for f in dataclasses.fields(d)}, "randomise": dict(d.randomise)}))
