"""MuJoCo plant against the Pinocchio model: one step, energy, loop closure, bad input."""

import mujoco
import numpy as np
import pinocchio as pin
import pytest
from helpers import computed_torque, rk4, semi_implicit_euler

from robot import MujocoPlant
from robot.kinematics import CRANKS


def _near_reference_states(reference, slide, count, seed):
    """States near the S with torques realising accelerations up to ~10x the S's peak."""
    rng = np.random.default_rng(seed)
    for _ in range(count):
        k = rng.integers(100, len(reference.t) - 100)
        y = reference.y[k] + np.r_[rng.normal(0, 1e-3, 2), rng.normal(0, 5e-3)]
        yd = reference.yd[k] + np.r_[rng.normal(0, 0.01, 2), rng.normal(0, 0.05)]
        f, g = slide.dynamics(y, yd)
        u = np.linalg.pinv(g) @ (np.r_[rng.uniform(-0.5, 0.5, 2), rng.uniform(-5, 5)] - f)
        yield y, yd, u


def test_one_control_step_matches_the_model_integrated_like_mujoco(slide, plant, reference):
    """Same state (after 3 warm-up steps, so the soft loops are in their steady regime), same
    torque, same scheme and substep: MuJoCo's implicitfast without damping is semi-implicit
    Euler. psi is compared in rad and, at the pin radius, in m."""
    scale = np.array([1.0, 1.0, slide.params.pin_radius])
    pos, psi, vel, pos_rk4, vel_rk4 = [], [], [], [], []
    for y, yd, u in _near_reference_states(reference, slide, 20, seed=5):
        plant.reset(y, yd)
        for _ in range(3):
            plant.step(u)
        y0, yd0 = plant.state()
        plant.step(u)
        y1, yd1 = plant.state()
        ye, yde = semi_implicit_euler(slide, y0, yd0, u, 0.01, 1e-3)
        yr, ydr, _ = rk4(slide, y0, yd0, u, 0.01, 40)
        pos.append(np.abs((y1 - ye) * scale).max())
        psi.append(abs(y1[2] - ye[2]))
        vel.append(np.linalg.norm(yd1 - yde) / np.linalg.norm(yd1))
        pos_rk4.append(np.abs((y1 - yr) * scale).max())
        vel_rk4.append(np.linalg.norm(yd1 - ydr) / np.linalg.norm(yd1))
    assert max(pos) <= 1e-7          # m
    assert max(psi) <= 1e-7          # rad
    assert max(vel) <= 1e-4
    # MuJoCo vs a fine RK4 (40 substeps): the first-order Euler error, recorded (~2.5e-6 m)
    assert 1e-7 < max(pos_rk4) <= 1e-5
    assert max(vel_rk4) <= 1e-4


def _crank_power(slide):
    def power(y, yd, u):
        return float(u @ slide.joint_velocities(y, yd)[CRANKS])
    return power


def _pinocchio_kinetic_energy(slide, y, yd):
    mass = pin.crba(slide.model, slide.data, slide.inverse_kinematics(y))
    mass = np.triu(mass) + np.triu(mass, 1).T
    qd = slide.joint_velocities(y, yd)
    return 0.5 * qd @ mass @ qd


def _mujoco_kinetic_energy(model, data):
    mass = np.zeros((model.nv, model.nv))
    mujoco.mj_fullM(model, data, mass)
    return 0.5 * data.qvel @ mass @ data.qvel


def _tracking_torques(slide, reference, start, steps):
    """Torques of a computed-torque PD along the nominal model, from the reference state."""
    y, yd = reference.y[start].copy(), reference.yd[start].copy()
    torques = []
    for k in range(start, start + steps):
        u = computed_torque(slide, y, yd, reference.y[k], reference.yd[k], reference.ydd[k])
        torques.append(u)
        y, yd, _ = rk4(slide, y, yd, u, 0.01, 2)
    return torques


def test_energy_change_equals_drive_work(slide, reference):
    """No friction: kinetic energy change = work of the drive torques, from rest through the
    S's start ramp (0 - 2 s)."""
    start, steps = 0, 200
    torques = _tracking_torques(slide, reference, start, steps)
    power = _crank_power(slide)
    # Pinocchio model, RK4 with the work as an extra state
    y, yd = reference.y[start].copy(), reference.yd[start].copy()
    e0, work = _pinocchio_kinetic_energy(slide, y, yd), 0.0
    for u in torques:
        y, yd, w = rk4(slide, y, yd, u, 0.01, 10, power)
        work += w
    assert work > 1e-3
    assert abs(_pinocchio_kinetic_energy(slide, y, yd) - e0 - work) <= 1e-9 * work
    # MuJoCo, substep by substep, work by the trapezoid rule on the crank velocities
    plant = MujocoPlant(slide)
    plant.reset(reference.y[start], reference.yd[start])
    m, d = plant.model, plant.data
    h = m.opt.timestep
    e0, work = _mujoco_kinetic_energy(m, d), 0.0
    for u in torques:
        d.ctrl[:] = u
        for _ in range(plant.nstep):
            before = d.qvel[CRANKS].copy()
            mujoco.mj_step(m, d)
            work += h * u @ (before + d.qvel[CRANKS]) / 2
    mujoco.mj_forward(m, d)
    assert abs(_mujoco_kinetic_energy(m, d) - e0 - work) <= 1e-3 * work


def test_loops_stay_closed_over_ten_seconds_of_pd_tracking(slide, reference):
    plant = MujocoPlant(slide)
    plant.reset(reference.y[0], reference.yd[0])
    worst, error = 0.0, 0.0
    for k in range(1000):
        i = min(k, len(reference.t) - 1)
        y, yd = plant.state()
        error = max(error, np.abs(y[:2] - reference.y[i, :2]).max())
        plant.step(computed_torque(slide, y, yd, reference.y[i], reference.yd[i], reference.ydd[i]))
        worst = max(worst, plant.loop_violation())
    assert plant.time == pytest.approx(10.0)
    assert worst <= 1e-6
    assert error <= 1e-4                      # the plant really followed the S


def test_reset_gives_consistent_joints_and_state_copies(slide, plant):
    y, yd = np.array([0.02, -0.01, 0.03]), np.array([0.05, 0.02, -0.1])
    plant.reset(y, yd)
    assert plant.loop_violation() <= 1e-14
    got_y, got_yd = plant.state()
    assert np.array_equal(got_y, y) and np.array_equal(got_yd, yd)
    got_y[0] = 1.0
    assert plant.state()[0][0] == y[0]
    assert plant.time == 0.0


def test_bad_plant_input_is_rejected(slide, plant):
    with pytest.raises(ValueError, match=r"u has shape \(3,\), expected \(4,\)"):
        plant.step(np.zeros(3))
    with pytest.raises(ValueError, match=r"u = .*NaN"):
        plant.step(np.array([0.0, np.nan, 0.0, 0.0]))
    with pytest.raises(ValueError, match=r"yd has shape \(2,\), expected \(3,\)"):
        plant.reset(np.zeros(3), np.zeros(2))
    with pytest.raises(ValueError, match="out of reach"):
        plant.reset(np.array([0.4, 0.0, 0.0]), np.zeros(3))
    with pytest.raises(ValueError, match=r"control_period = 0.0105: must be a whole multiple \(>= 1\) of timestep"):
        MujocoPlant(slide, control_period=0.0105)


def test_platform_wrench_acts_like_a_force_on_the_platform(slide, plant):
    """A wrench w on the platform adds M_y^{-1} w to y'' (generalised forces of x, y, psi)."""
    y, yd = np.array([0.01, 0.02, 0.0]), np.zeros(3)
    wrench = np.array([0.3, -0.2, 0.01])
    plant.reset(y, yd)
    plant.step(np.zeros(4), platform_wrench=wrench)
    moved, _ = plant.state()
    plant.reset(y, yd)
    plant.step(np.zeros(4))
    assert np.allclose(plant.state()[0], y, rtol=0, atol=1e-12)   # no torque, no wrench: at rest
    kin = slide.kinematics
    s = kin.jacobian(y)
    mass = pin.crba(slide.model, slide.data, slide.inverse_kinematics(y))
    mass = np.triu(mass) + np.triu(mass, 1).T
    accel = np.linalg.solve(s.T @ mass @ s, wrench)
    expected = y + 0.5 * accel * 0.01**2 * (1 + 1 / plant.nstep)    # semi-implicit Euler, 10 substeps
    assert np.allclose(moved, expected, rtol=2e-3, atol=1e-12)
    with pytest.raises(ValueError, match=r"platform_wrench has shape \(2,\), expected \(3,\)"):
        plant.step(np.zeros(4), platform_wrench=np.zeros(2))


def test_rk4_plant_lands_on_the_exact_solution(slide, reference):
    """With integrator="rk4" one control step is within 1e-8 m of a fine RK4 of the model,
    where implicitfast's Euler is ~2.5e-6 m off (its 1 + 1/n position response to u)."""
    plant = MujocoPlant(slide, integrator="rk4")
    pos, vel = [], []
    for y, yd, u in _near_reference_states(reference, slide, 10, seed=9):
        plant.reset(y, yd)
        plant.step(u)
        y0, yd0 = plant.state()
        plant.step(u)
        y1, yd1 = plant.state()
        yr, ydr, _ = rk4(slide, y0, yd0, u, 0.01, 40)
        pos.append(np.abs((y1 - yr) * np.array([1.0, 1.0, slide.params.pin_radius])).max())
        vel.append(np.linalg.norm(yd1 - ydr) / np.linalg.norm(yd1))
    assert max(pos) <= 1e-8
    assert max(vel) <= 1e-5
    assert plant.loop_violation() <= 1e-8
    with pytest.raises(ValueError, match=r"integrator = 'rk45': must be one of \['implicitfast', 'rk4'\]"):
        MujocoPlant(slide, integrator="rk45")
