"""Drives that saturate as real ones do, and an MJCF that states the plant's integrator."""

import math

import mujoco
import numpy as np
import pytest

from robot import MovingSlide, MujocoPlant


def test_mjcf_states_the_integrator_the_plant_uses(slide):
    for name, value in (("implicitfast", mujoco.mjtIntegrator.mjINT_IMPLICITFAST),
                        ("rk4", mujoco.mjtIntegrator.mjINT_RK4)):
        model = mujoco.MjModel.from_xml_string(slide.mjcf(integrator=name))
        assert model.opt.integrator == value
        assert MujocoPlant(slide, integrator=name).model.opt.integrator == value
    # only the integrator attribute differs between the two texts
    a, b = slide.mjcf().splitlines(), slide.mjcf(integrator="rk4").splitlines()
    assert [(x, y) for x, y in zip(a, b) if x != y] == [
        ('  <option timestep="0.001" integrator="implicitfast" gravity="0 0 -9.81">',
         '  <option timestep="0.001" integrator="RK4" gravity="0 0 -9.81">')]


def test_torque_limit_is_mujocos_ctrlrange_and_saturates(slide):
    plant = MujocoPlant(slide, torque_limit=0.5)
    assert np.all(plant.model.actuator_ctrllimited == 1)
    assert np.allclose(plant.model.actuator_ctrlrange, [[-0.5, 0.5]] * 4, rtol=0, atol=0)
    free = MujocoPlant(slide)
    u = np.array([2.0, -0.3, 0.45, -0.9])
    for p in (plant, free):
        p.reset(np.zeros(3), np.zeros(3))
        p.step(u)
    clipped = np.clip(u, -0.5, 0.5)
    assert np.array_equal(plant.applied_torque, clipped)
    assert np.array_equal(free.applied_torque, u)
    # the saturated plant moves exactly as an unlimited one driven by the clipped torque
    free.reset(np.zeros(3), np.zeros(3))
    free.step(clipped)
    assert all(np.array_equal(a, b) for a, b in zip(plant.state(), free.state()))


def test_torque_rate_limit_slews_by_rate_times_period(slide):
    plant = MujocoPlant(slide, torque_rate_limit=20.0, torque_limit=0.5)   # 0.2 N m per 0.01 s
    plant.reset(np.zeros(3), np.zeros(3))
    applied = []
    for u in ([1.0, -0.1, 0.0, 0.3], [1.0, -1.0, 0.0, 0.3], [1.0, -1.0, 0.0, 0.3], [-1.0, 0.0, 0.0, 0.3]):
        plant.step(np.array(u))
        applied.append(plant.applied_torque)
    assert np.allclose(applied, [[0.2, -0.1, 0.0, 0.2], [0.4, -0.3, 0.0, 0.3], [0.5, -0.5, 0.0, 0.3],
                                 [0.3, -0.3, 0.0, 0.3]], rtol=0, atol=1e-15)
    assert np.abs(np.diff(np.vstack(([0.0] * 4, applied)), axis=0)).max() <= 0.2 + 1e-15
    plant.reset(np.zeros(3), np.zeros(3))
    plant.step(np.ones(4))
    assert np.allclose(plant.applied_torque, 0.2, atol=1e-15)      # reset: the drives start from zero


def test_crank_state_is_the_joints_the_encoders_see(slide, plant):
    y, yd = np.array([0.01, 0.02, -0.03]), np.array([0.1, -0.05, 0.2])
    plant.reset(y, yd)
    theta, rate = plant.crank_state()
    assert np.allclose(theta, slide.inverse_kinematics(y)[3::2], rtol=0, atol=1e-15)
    assert np.allclose(rate, slide.joint_velocities(y, yd)[3::2], rtol=0, atol=1e-15)


@pytest.mark.parametrize(("kwargs", "message"), [
    ({"torque_limit": 0.0}, r"torque_limit = 0.0: must lie in \(0, inf\] N m"),
    ({"torque_limit": math.nan}, r"torque_limit = nan"),
    ({"torque_rate_limit": -1.0}, r"torque_rate_limit = -1.0: must lie in \(0, inf\] N m/s"),
    ({"integrator": "euler"}, r"integrator = 'euler': must be one of"),
])
def test_bad_drive_settings_are_rejected(slide, kwargs, message):
    with pytest.raises(ValueError, match=message):
        MujocoPlant(slide, **kwargs)


def test_bad_mjcf_integrator_is_rejected():
    with pytest.raises(ValueError, match=r"integrator = 'RK4': must be one of \['implicitfast', 'rk4'\]"):
        MovingSlide().mjcf(integrator="RK4")
