"""The MJCF and the Pinocchio model are the same robot (both built from SlideParameters)."""

import mujoco
import numpy as np
import pytest
from helpers import joint_space_errors

from robot import MovingSlide, SlideParameters


def test_mjcf_options_follow_robot_md(plant):
    m = plant.model
    assert m.opt.timestep == 1e-3
    assert m.opt.integrator == mujoco.mjtIntegrator.mjINT_IMPLICITFAST
    assert m.opt.disableflags & mujoco.mjtDisableBit.mjDSBL_CONTACT
    assert np.allclose(m.eq_solref, [0.002, 1.0])
    assert np.allclose(m.eq_solimp, [0.9999, 0.9999, 0.001, 0.5, 2.0])
    assert list(m.eq_type) == [mujoco.mjtEq.mjEQ_CONNECT] * 4
    assert [m.joint(i).name for i in range(3)] == ["x", "y", "psi"]
    assert [m.actuator(i).name for i in range(4)] == [f"drive{i}" for i in range(4)]
    assert [m.joint(m.actuator_trnid[i, 0]).name for i in range(4)] == [f"crank{i}" for i in range(4)]
    assert m.opt.gravity[0] == m.opt.gravity[1] == 0.0                   # no gravity in the plane


def test_qpos0_is_the_assembled_home_pose(slide, plant):
    m = plant.model
    d = mujoco.MjData(m)
    mujoco.mj_forward(m, d)
    assert np.allclose(m.qpos0, slide.inverse_kinematics(np.zeros(3)), atol=1e-15)
    tips = [d.site(f"tip{i}").xpos for i in range(4)]
    pins = [d.site(f"pin{i}").xpos for i in range(4)]
    assert max(np.linalg.norm(t - p) for t, p in zip(tips, pins)) <= 1e-15


def test_mass_matrix_and_bias_agree_with_mujoco(slide, plant, random_states):
    worst_mass, worst_bias = joint_space_errors(slide, plant, random_states[:20], seed=11)
    assert worst_mass <= 1e-13
    assert worst_bias <= 1e-13


def test_a_different_parameter_set_reaches_both_models():
    heavy = MovingSlide(SlideParameters(platform_mass=5.0))
    assert heavy.model.inertias[3].mass == 5.0
    assert 'mass="5.0"' in heavy.mjcf()
    _, g_heavy = heavy.dynamics(np.zeros(3), np.zeros(3))
    _, g = MovingSlide().dynamics(np.zeros(3), np.zeros(3))
    assert np.abs(g_heavy[:2]).max() < np.abs(g[:2]).max()


def test_bad_timestep_is_rejected(slide):
    with pytest.raises(ValueError, match=r"timestep = 0.0: must lie in \(0, 0.01\] s"):
        slide.mjcf(timestep=0.0)
