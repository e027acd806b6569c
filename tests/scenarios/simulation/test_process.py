"""The process disturbance of eq. 1 on MuJoCo: the wrench pulse pair moves the state by
B_xw w over one Ts, to first order (MuJoCo with vs without the wrench, against B_xw w)."""

from __future__ import annotations

import numpy as np
import pytest

from robot import MovingSlide, MujocoPlant
from robot.kinematics import CRANKS
from scenarios.simulation.process import WrenchRealisation, reduced_mass_matrix

TS = 0.01
STATES = [(np.array([0.0, 0.0, 0.0]), np.zeros(3)),
          (np.array([0.012, -0.018, 0.15]), np.array([0.03, -0.02, 0.1]))]


@pytest.fixture(scope="module")
def slide():
    return MovingSlide()


def test_reduced_mass_matrix_reproduces_g(slide):
    """M_y^{-1} S' B_act is the model's g (eq. 36), computed there by another route."""
    for y, yd in STATES:
        S = slide.joint_velocities(np.tile(y, (3, 1)), np.eye(3)).T
        B_act = np.zeros((S.shape[0], 4))
        B_act[CRANKS] = np.eye(4)
        g = slide.dynamics(y, yd)[1]
        My = reduced_mass_matrix(slide, y)
        assert np.allclose(My, My.T) and np.linalg.eigvalsh(My).min() > 0
        np.testing.assert_allclose(np.linalg.solve(My, S.T @ B_act), g, rtol=1e-10, atol=1e-10)


def _state_change(slide, y, yd, u, wrenches):
    plant = MujocoPlant(slide, control_period=TS / 2, timestep=1e-3, integrator="rk4")
    plant.reset(y, yd)
    for wrench in wrenches:
        plant.step(u, platform_wrench=wrench)
    return np.concatenate(plant.state())


@pytest.mark.parametrize("B_xw", ["identity", "mixed"])
def test_pulse_pair_realises_B_xw_w_to_first_order(slide, B_xw):
    """Every row of B_xw w is met to first order except a psi' cross-term from the position
    rows: the pair's accelerations ~ w / (Ts/2)^2 amplify the MuJoCo (soft loop closures) vs
    Pinocchio difference in the psi-force coupling; measured up to 0.46 |w| (documented)."""
    rng = np.random.default_rng(4)
    B = np.eye(6) if B_xw == "identity" else np.eye(6) + 0.3 * rng.standard_normal((6, 6))
    realisation = WrenchRealisation(slide, B, TS)
    u = np.array([0.2, -0.1, 0.05, 0.1])
    for y, yd in STATES:
        free = _state_change(slide, y, yd, u, [None, None])
        residuals, direction = [], rng.standard_normal(6)
        for scale in (1e-5, 1e-6):
            w = scale * direction
            target = B @ w
            moved = _state_change(slide, y, yd, u, realisation.wrenches(y, yd, u, w)) - free
            residual = (moved - target) / np.linalg.norm(target)
            assert np.abs(residual[:5]).max() < 5e-3, (scale, residual)
            assert abs(residual[5]) < 0.5, (scale, residual)
            residuals.append(residual)
        # the residual is linear in w (no higher-order term): the same per unit w at a tenth of w
        np.testing.assert_allclose(residuals[1], residuals[0], atol=1e-3)


def test_one_wrench_over_ts_would_miss_the_position_rows(slide):
    """Why a pair: the mean of the pair held over all of Ts moves the position by ~ Ts v / 2."""
    y, yd = STATES[1]
    realisation = WrenchRealisation(slide, np.eye(6), TS)
    u = np.zeros(4)
    w = np.array([0.0, 0.0, 0.0, 1e-4, 0.0, 0.0])        # a pure x-velocity change
    free = _state_change(slide, y, yd, u, [None, None])
    pair = _state_change(slide, y, yd, u, realisation.wrenches(y, yd, u, w)) - free
    single = realisation.wrenches(y, yd, u, w).mean(axis=0)
    held = _state_change(slide, y, yd, u, [single, single]) - free
    assert abs(pair[0]) < 1e-3 * 1e-4 * TS and abs(held[0] - TS / 2 * 1e-4) < 0.05 * TS / 2 * 1e-4
