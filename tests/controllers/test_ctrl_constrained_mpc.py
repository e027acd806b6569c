"""Constrained MPC (controllers.horizon_qp): the closed form when no bound is active, an
independent QP solve (cvxpy + Clarabel) when bounds are active, and the bounds themselves."""

from __future__ import annotations

import numpy as np
import pytest
from naive_mpc import cvxpy_plan, horizon_matrices, naive_plan

from controllers import MPC, MPCSettings, TunedMPC, TunedMPCSettings
from controllers.horizon_qp import (
    PRIMAL_TOL,
    HorizonQP,
    ToeplitzTranspose,
    block_toeplitz,
)
from controllers.mpc import _Weights, predictions

TARGET = np.array([0.01, -0.005, 0.02])          # a step the paper plant answers with |u| up to 4.3 N m
QP_AGREEMENT = 1e-8                              # N m: daqp against Clarabel at tolerances 1e-12
LIMITS = [{"torque_limit": 0.5}, {"torque_rate_limit": 20.0},
          {"torque_limit": (0.5, 1.0, 0.8, 2.0), "torque_rate_limit": 30.0}]


def closed_loop(mpc, A, B, steps=40):
    """States, torques and diagnostics of mpc on the linear plant (A, B) after a step in the reference."""
    x, xs, us, flags = np.zeros(6), [], [], []
    r = np.tile(TARGET, (mpc.horizon + 1, 1))
    for _ in range(steps):
        u = mpc.step(x, r)
        xs.append(x)
        us.append(u)
        flags.append(mpc.diagnostics().get("bounds_active", 0.0))
        x = A @ x + B @ u
    return np.array(xs), np.array(us), np.array(flags), r


@pytest.mark.parametrize("horizon", [1, 4, 10])
def test_full_scaled_prediction_matrix_and_its_transpose_product(horizon, random_model):
    """block_toeplitz(g) is Q_Y G_p,k Q_U^-1 written out (eq. 12); G~' z without forming G~ equals it."""
    A, B = random_model
    s = MPCSettings(horizon=horizon, Qy=0.05, Qu=1e-4)
    _, G, QY, QU, _ = horizon_matrices(s, A, B, np.zeros((horizon + 1, 3)))
    g = _Weights(s.Qy, s.Qu).markov(predictions(A, B, np.zeros((6, 1)), horizon)[0])
    expected = QY @ G @ np.linalg.inv(QU)
    np.testing.assert_allclose(block_toeplitz(g, horizon), expected, rtol=1e-13, atol=1e-13 * np.abs(expected).max())
    z = np.random.default_rng(horizon).standard_normal(3 * horizon)
    np.testing.assert_allclose(ToeplitzTranspose(horizon)(g, z).ravel(), expected.T @ z,
                               rtol=1e-12, atol=1e-12 * np.abs(expected.T @ z).max())


@pytest.mark.parametrize("preview", [False, True])
def test_daqp_without_active_bound_equals_closed_form(preview, paper_model):
    """The QP solved by daqp (not the feasibility shortcut) with bounds that are never reached."""
    A, B = paper_model
    s = MPCSettings(horizon=10, preview=preview)
    rng = np.random.default_rng(3)
    x, r = 1e-2 * rng.standard_normal(6), 1e-2 * rng.standard_normal((s.horizon + 1, 3))
    weights = _Weights(s.Qy, s.Qu)
    G, Fx = predictions(A, B, x[:, None], s.horizon)
    R = r[1:] if preview else r[1]
    e = weights.outputs((R - Fx[:, :, 0])[:, :, None]).ravel()
    g_full = block_toeplitz(weights.markov(G), s.horizon)
    expected = naive_plan(s, A, B, x, r)
    qp = HorizonQP(s.horizon, np.full(4, 1e3 * np.abs(expected).max()), np.full(4, 1e3 * np.abs(expected).max()))
    for Qu in (s.Qu, s.Qu * np.eye(4 * s.horizon)):        # the q I fast path and the general Q_U
        U = qp.solve(g_full, e, Qu, np.zeros(4))
        assert qp.active == 0
        assert np.linalg.norm(U - expected) <= 1e-9 * np.linalg.norm(expected)


@pytest.mark.parametrize("preview", [False, True])
def test_inactive_bounds_give_the_unconstrained_law_bit_for_bit(preview, paper_linearise, paper_model):
    free = MPC(MPCSettings(preview=preview), paper_linearise)
    loose = MPC(MPCSettings(preview=preview, constrained=True, torque_limit=100.0, torque_rate_limit=1e5),
                paper_linearise)
    _, u_free, _, _ = closed_loop(free, *paper_model)
    _, u_loose, flags, _ = closed_loop(loose, *paper_model)
    np.testing.assert_array_equal(u_loose, u_free)
    assert not flags.any()


@pytest.mark.parametrize("preview", [False, True])
@pytest.mark.parametrize("limits", LIMITS)
def test_active_bounds_hold_and_match_an_independent_qp(limits, preview, paper_linearise, paper_model):
    A, B = paper_model
    s = MPCSettings(horizon=10, preview=preview, constrained=True, **limits)
    mpc = MPC(s, paper_linearise)
    xs, us, flags, r = closed_loop(mpc, A, B)
    assert flags[0] == 1.0 and flags.sum() >= 3            # the step saturates the first moves
    assert flags[-1] == 0.0                                # settled: no bound active
    if s.torque_limit is not None:
        assert np.all(np.abs(us) <= np.array(s.torque_limit) + PRIMAL_TOL)
    if s.torque_rate_limit is not None:
        delta = np.diff(us, axis=0, prepend=np.zeros((1, 4)))
        assert np.all(np.abs(delta) <= np.array(s.torque_rate_limit) * s.Ts + PRIMAL_TOL)
    previous = np.vstack((np.zeros(4), us[:-1]))
    for k in np.flatnonzero(flags)[:6]:
        expected = cvxpy_plan(s, A, B, xs[k], r, previous[k])[:4]
        np.testing.assert_allclose(us[k], expected, rtol=0, atol=QP_AGREEMENT)
    # the tracking still converges to the target
    assert np.abs(xs[-1][:3] - TARGET).max() < 1e-4


def test_matrix_input_weight_constrained_matches_independent_qp(paper_linearise, paper_model):
    A, B = paper_model
    Qu = 1e-4 * np.diag([1.0, 2.0, 0.5, 1.5])
    s = MPCSettings(horizon=6, preview=True, Qu=Qu, constrained=True, torque_limit=0.7, torque_rate_limit=40.0)
    xs, us, flags, r = closed_loop(MPC(s, paper_linearise), A, B, steps=5)
    assert flags[0] == 1.0
    np.testing.assert_allclose(us[0], cvxpy_plan(s, A, B, xs[0], r, np.zeros(4))[:4], rtol=0, atol=QP_AGREEMENT)


def test_tuned_mpc_takes_the_constraints(paper_linearise, paper_model):
    s = TunedMPCSettings(preview=True, constrained=True, torque_limit=0.5)
    tuned = TunedMPC(s, paper_linearise)
    _, us, flags, _ = closed_loop(tuned, *paper_model)
    assert np.abs(us).max() <= 0.5 + PRIMAL_TOL and flags[0] == 1.0
    assert {"q_y_x", "bounds_active", "active_bounds"} <= set(tuned.diagnostics())
    tuned.reset()
    assert tuned.diagnostics()["bounds_active"] == 0.0


def test_rate_bound_cannot_hold_with_the_box_from_outside_it():
    """u_(k-1) outside the box: no plan meets both bounds, and the solver is not asked."""
    qp = HorizonQP(2, np.full(4, 1.0), np.full(4, 0.1))
    with pytest.raises(ValueError, match=r"previous torque .* outside the torque limit"):
        qp.solve(np.eye(6, 8), np.ones(6), 1e-4 * np.eye(8), np.array([2.0, 0.0, 0.0, 0.0]))


def test_unconstrained_mpc_reports_nothing(paper_linearise):
    assert MPC(MPCSettings(torque_limit=1.0), paper_linearise).diagnostics() == {}
