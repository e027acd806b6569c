"""The exact Jacobian model (robot.jacobian) against the reduced model of robot.slide, a centred
finite difference of it, and a centred finite difference of the MuJoCo RK4 map over Ts."""

from __future__ import annotations

import numpy as np
import pytest
from helpers import computed_torque, rk4

from robot import MujocoPlant
from robot.jacobian import JacobianModel

TS = 0.01
# measured on the five states of along_s (h = 1e-6 in x, 1e-4 in u): the ZOH of the
# linearisation at x_k is 1e-4 .. 5.5e-4 from the MuJoCo map's Jacobian in A (an O(Ts^2)
# term: the Jacobian changes over the period), 0.3e-4 .. 2.8e-4 in B; the state-dependent
# form of eqs. 37-38 is 6.8e-3 .. 4.4e-2 off in A (its A21 = 0)
A_TOL, B_TOL, NEXT_TOL = 1e-3, 5e-4, 5e-6


@pytest.fixture(scope="module")
def model(slide) -> JacobianModel:
    return JacobianModel(slide)


@pytest.fixture(scope="module")
def along_s(slide, reference):
    """(y, y', u) at five points of the S (rest, peak speed, ...), psi' + 0.3 rad/s, u a tracking torque."""
    speed = np.linalg.norm(reference.yd[:, :2], axis=1)
    n = len(reference.t)
    states = []
    for k in (0, n // 4, int(np.argmax(speed)), n // 2, 3 * n // 4):
        y, yd = reference.y[k], reference.yd[k] + np.array([0.0, 0.0, 0.3])
        states.append((y, yd, computed_torque(slide, y, yd, reference.y[k], reference.yd[k], reference.ydd[k])))
    return states


def test_acceleration_and_its_velocity_and_torque_jacobians_are_the_reduced_model(slide, model, random_states):
    """y'' = f + g u, d y''/d y' = 2 N (f = N y' is quadratic in y'), d y''/d u = g (eq. 36)."""
    rng = np.random.default_rng(2)
    for y, yd in random_states[:20]:
        u = rng.uniform(-1.0, 1.0, 4)
        f, g = slide.dynamics(y, yd)
        ac, _ = slide.continuous_model(y, yd)
        Jc, Bc, c0 = model.continuous(y, yd, u)
        scale = np.abs(g).max()
        np.testing.assert_allclose(model.acceleration(y, yd, u), f + g @ u, rtol=0, atol=1e-12 * scale)
        np.testing.assert_allclose(c0, np.r_[yd, f + g @ u], rtol=0, atol=1e-12 * scale)
        np.testing.assert_allclose(Jc[3:, 3:], 2.0 * ac[3:, 3:], rtol=0, atol=1e-12 * scale)
        np.testing.assert_allclose(Bc, np.vstack((np.zeros((3, 4)), g)), rtol=0, atol=1e-12 * scale)
        np.testing.assert_array_equal(Jc[:3], np.hstack((np.zeros((3, 3)), np.eye(3))))


def test_pose_jacobian_equals_a_centred_difference_of_the_model(slide, model, random_states):
    """d y''/d y (what eqs. 37-38 drop) against (a(y + h e_j) - a(y - h e_j)) / 2h, h = 1e-6 (error ~h^2)."""
    rng = np.random.default_rng(3)
    h = 1e-6
    for y, yd in random_states[:10]:
        u = rng.uniform(-1.0, 1.0, 4)
        Jc, _, _ = model.continuous(y, yd, u)

        def acc(pose, yd=yd, u=u):
            f, g = slide.dynamics(pose, yd)
            return f + g @ u
        fd = np.column_stack([(acc(y + e) - acc(y - e)) / (2 * h) for e in h * np.eye(3)])
        np.testing.assert_allclose(Jc[3:, :3], fd, rtol=0, atol=1e-7 * np.abs(fd).max())


def test_discrete_jacobian_matches_the_mujoco_rk4_map(slide, model, along_s):
    """Entrywise against a centred difference of the MuJoCo RK4 map over Ts, and much closer
    than the state-dependent form (eqs. 37-38)."""
    plant = MujocoPlant(slide, control_period=TS, integrator="rk4")

    def F(x, u):
        plant.reset(x[:3], x[3:])
        plant.step(u)
        return np.concatenate(plant.state())
    for y, yd, u in along_s:
        x = np.r_[y, yd]
        A_fd = np.column_stack([(F(x + e, u) - F(x - e, u)) / 2e-6 for e in 1e-6 * np.eye(6)])
        B_fd = np.column_stack([(F(x, u + e) - F(x, u - e)) / 2e-4 for e in 1e-4 * np.eye(4)])
        A, B, x_next = model.discrete(y, yd, u, TS)
        A_sdc, _ = slide.discrete_model(y, yd, TS)
        assert np.abs(A - A_fd).max() <= A_TOL
        assert np.abs(B - B_fd).max() <= B_TOL
        assert np.abs(x_next - F(x, u)).max() <= NEXT_TOL
        assert np.abs(A - A_fd).max() <= np.abs(A_sdc - A_fd).max() / 10


def test_zoh_error_falls_with_ts_squared(slide, model, along_s):
    """Against the exact RK4 map of the model itself: halving Ts quarters the A error (the
    only approximation is the ZOH of the linearisation at x_k)."""
    y, yd, u = along_s[1]
    x = np.r_[y, yd]
    errors = []
    for Ts in (0.01, 0.005):
        def F(z, Ts=Ts):
            a, b, _ = rk4(slide, z[:3], z[3:], u, Ts, 40)
            return np.r_[a, b]
        A_fd = np.column_stack([(F(x + e) - F(x - e)) / 2e-6 for e in 1e-6 * np.eye(6)])
        errors.append(np.abs(model.discrete(y, yd, u, Ts)[0] - A_fd).max())
    assert errors[1] / errors[0] == pytest.approx(0.25, abs=0.03)


def test_bad_input_is_rejected(model):
    with pytest.raises(ValueError, match=r"Ts = 0.0: must lie in \(0, inf\) s"):
        model.discrete(np.zeros(3), np.zeros(3), np.zeros(4), 0.0)
    with pytest.raises(ValueError, match=r"out of reach"):
        model.continuous(np.array([1.0, 0.0, 0.0]), np.zeros(3), np.zeros(4))
    with pytest.raises(ValueError, match=r"u has shape \(3,\)"):
        model.continuous(np.zeros(3), np.zeros(3), np.zeros(3))
