"""MPC against the closed form of eq. 15, the gains of eq. 20 and linear closed loops."""

from __future__ import annotations

import numpy as np
import pytest
from naive_mpc import naive_first_move

from controllers import MPC, Controller, MPCSettings, constant_reference_gains


def _spd(rng, n, scale):
    M = rng.standard_normal((n, n))
    return scale * (np.eye(n) + 0.2 * (M + M.T) / np.sqrt(n))


@pytest.mark.parametrize("preview", [False, True])
@pytest.mark.parametrize("horizon", [1, 3, 10])
@pytest.mark.parametrize("plant", ["paper_model", "random_model"])
def test_step_equals_closed_form_eq15(plant, horizon, preview, request, paper_model):
    A, B = request.getfixturevalue(plant)
    rng = np.random.default_rng(horizon)
    qu = 1e-4 * np.abs(B).max() / np.abs(paper_model[1]).max()         # same conditioning as the paper plant
    for Qy, Qu in [(0.05, qu), (_spd(rng, 3, 0.05), _spd(rng, 4, qu))]:
        s = MPCSettings(horizon=horizon, Qy=Qy, Qu=Qu, preview=preview)
        mpc = MPC(s, lambda y, yd: (A, B))
        x = 1e-2 * rng.standard_normal(6)
        r = 1e-2 * rng.standard_normal((mpc.horizon + 1, 3))
        u, expected = mpc.step(x, r), naive_first_move(s, A, B, x, r)
        assert np.linalg.norm(u - expected) <= 1e-10 * np.linalg.norm(expected)


def test_step_relinearises_at_measured_state(paper_model):
    A, B = paper_model
    seen = []

    def linearise(y, yd):
        seen.append(np.concatenate([y, yd]))
        return A * (1 + yd[0]), B * (1 + y[0])           # a state-dependent model

    s = MPCSettings(horizon=5, preview=True)
    x = np.array([0.1, 0.0, 0.0, 0.2, 0.0, 0.0])
    r = np.full((6, 3), 0.01)
    u = MPC(s, linearise).step(x, r)
    np.testing.assert_array_equal(seen[-1], x)
    expected = naive_first_move(s, A * 1.2, B * 1.1, x, r)
    assert np.linalg.norm(u - expected) <= 1e-10 * np.linalg.norm(expected)


@pytest.mark.parametrize("preview", [False, True])
@pytest.mark.parametrize("plant", ["paper_model", "random_model"])
def test_constant_reference_gives_eq20_law(plant, preview, request):
    A, B = request.getfixturevalue(plant)
    s = MPCSettings(horizon=10, preview=preview)
    Kx, Kr = constant_reference_gains(s, A, B)
    mpc = MPC(s, lambda y, yd: (A, B))
    rng = np.random.default_rng(1)
    for _ in range(3):
        x, rc = 1e-2 * rng.standard_normal(6), 1e-2 * rng.standard_normal(3)
        u = mpc.step(x, np.tile(rc, (mpc.horizon + 1, 1)))
        assert np.linalg.norm(u - (Kx @ x + Kr @ rc)) <= 1e-10 * np.linalg.norm(u)
    # Kx is the state-feedback part of eq. 15: the response to x with R = 0
    for i in range(6):
        e_i = np.eye(6)[i]
        col = naive_first_move(s, A, B, e_i, np.zeros((mpc.horizon + 1, 3)))
        np.testing.assert_allclose(Kx[:, i], col, rtol=1e-9, atol=1e-9 * np.abs(Kx).max())


def test_paper_gains_hold_a_pose_at_rest(paper_model):
    """A [r; 0] = [r; 0] for eq. 39, so u = 0 there: Kr = -Kx [I; 0] (unit DC gain)."""
    Kx, Kr = constant_reference_gains(MPCSettings(), *paper_model)
    np.testing.assert_allclose(Kr, -Kx[:, :3], rtol=0, atol=1e-10 * np.abs(Kr).max())
    A, B = paper_model
    assert max(abs(np.linalg.eigvals(A + B @ Kx))) == pytest.approx(0.7975, abs=1e-4)


@pytest.mark.parametrize("preview", [False, True])
def test_closed_loop_step_error_vanishes(preview, simulate, paper_linearise):
    target = np.array([0.01, -0.02, 0.05])
    y, u, _ = simulate(MPC(MPCSettings(preview=preview), paper_linearise), np.tile(target, (300, 1)))
    assert np.abs(y[100:] - target).max() < 1e-10
    assert np.abs(u[-1]).max() < 1e-8


def test_closed_loop_ramp_with_preview_has_no_lag(simulate, paper_linearise):
    """With the known future reference the ramp is followed exactly; without it a constant lag stays."""
    reference = np.outer(0.01 * np.arange(400), [0.05, 0.02, -0.1])
    errors = {}
    for preview in (False, True):
        y, _, _ = simulate(MPC(MPCSettings(preview=preview), paper_linearise), reference)
        errors[preview] = y[150:300] - reference[150:300]
    assert np.abs(errors[True]).max() < 1e-8
    lag = errors[False]
    assert np.abs(lag - lag[-1]).max() < 1e-9                           # steady: bounded and constant
    assert np.abs(lag[-1][0]) == pytest.approx(1.94e-3, rel=0.01)


def test_mpc_is_a_controller(paper_linearise):
    for preview, horizon in ((False, 1), (True, 10)):
        mpc = MPC(MPCSettings(preview=preview), paper_linearise)
        assert isinstance(mpc, Controller)
        assert mpc.horizon == horizon and mpc.name == "MPC" and mpc.diagnostics() == {}
        mpc.reset()
        assert mpc.step(np.zeros(6), np.zeros((horizon + 1, 3))) == pytest.approx(np.zeros(4), abs=0)


def test_jacobian_model_predicts_affinely(paper_model):
    """model = "jacobian": x_{j+1} = A x_j + B u_j + d with d = x_{k+1} - A x_k - B u_{k-1} from the
    model's (A, B, x_{k+1}); eq. 15 with the free response F_p,k x_k + sum_m C A^m d."""
    A, B = paper_model
    d0 = np.array([1e-4, -2e-4, 5e-4, 1e-3, 0.0, -2e-3])      # a drift the linear model lacks
    seen = []

    def affine(y, yd, u_prev):
        seen.append(u_prev.copy())
        x = np.r_[y, yd]
        return A, B, A @ x + B @ u_prev + d0
    for preview in (False, True):
        s = MPCSettings(horizon=8, preview=preview, model="jacobian")
        mpc = MPC(s, affine)
        rng = np.random.default_rng(5)
        x, r = 1e-2 * rng.standard_normal(6), 1e-2 * rng.standard_normal((mpc.horizon + 1, 3))
        u0 = mpc.step(x, r)
        u1 = mpc.step(x, r)
        np.testing.assert_array_equal(seen[-2], np.zeros(4))   # after construction: u_(k-1) = 0
        np.testing.assert_array_equal(seen[-1], u0)            # then the torque applied last
        # the drift enters the free response: the same law as a linear model tracking R - sum C A^m d
        drift = np.cumsum([(np.linalg.matrix_power(A, m) @ d0)[:3] for m in range(s.horizon)], axis=0)
        shifted = np.vstack((r[:1], (r[1:] if preview else np.tile(r[1], (s.horizon, 1))) - drift))
        expected = naive_first_move(MPCSettings(horizon=8, preview=True), A, B, x, shifted)
        assert np.linalg.norm(u1 - expected) <= 1e-10 * np.linalg.norm(expected)
        mpc.reset()
        mpc.step(x, r)
        np.testing.assert_array_equal(seen[-1], np.zeros(4))   # reset forgets u_(k-1)


def test_jacobian_model_without_drift_is_the_linear_law(paper_model, paper_linearise):
    A, B = paper_model
    linear = MPC(MPCSettings(preview=True), paper_linearise)
    affine = MPC(MPCSettings(preview=True, model="jacobian"),
                 lambda y, yd, u: (A, B, A @ np.r_[y, yd] + B @ u))
    x, r = np.full(6, 1e-3), np.full((11, 3), 0.01)
    u = linear.step(x, r)
    assert np.linalg.norm(affine.step(x, r) - u) <= 1e-12 * np.linalg.norm(u)
