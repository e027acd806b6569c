"""Bad settings and bad step() arguments raise ValueError naming the field and the allowed range."""

from __future__ import annotations

import numpy as np
import pytest

from controllers import MPC, MPCSettings, StaticFeedback, TunedMPC, TunedMPCSettings


@pytest.mark.parametrize("kwargs, match", [
    ({"horizon": 0}, r"MPCSettings.horizon = 0: must be an integer >= 1"),
    ({"horizon": 2.5}, r"MPCSettings.horizon = 2.5: must be an integer >= 1"),
    ({"Ts": 0.0}, r"MPCSettings.Ts = 0.0: must be a finite number > 0"),
    ({"Qy": 0.0}, r"MPCSettings.Qy = 0.0: must be a finite scalar > 0 or a symmetric positive-definite \(3, 3\)"),
    ({"Qy": -0.05}, r"MPCSettings.Qy = -0.05: must be a finite scalar > 0"),
    ({"Qy": np.eye(4)}, r"MPCSettings.Qy = .*symmetric positive-definite \(3, 3\) matrix"),
    ({"Qy": -np.eye(3)}, r"MPCSettings.Qy = .*symmetric positive-definite \(3, 3\) matrix"),
    ({"Qu": 0.0}, r"MPCSettings.Qu = 0.0: must be a finite scalar > 0 or a symmetric positive-definite \(4, 4\)"),
    ({"Qu": np.ones((4, 4))}, r"MPCSettings.Qu = .*positive-definite \(4, 4\)"),
    ({"Qu": "big"}, r"MPCSettings.Qu = 'big': must be a finite scalar > 0"),
    ({"preview": "yes"}, r"MPCSettings.preview = 'yes': must be True or False"),
    ({"constrained": 1}, r"MPCSettings.constrained = 1: must be True or False"),
    ({"torque_limit": -1.0}, r"MPCSettings.torque_limit = -1.0: must be None, a finite number > 0 or 4 of them"),
    ({"torque_limit": (1.0, 2.0, 3.0)}, r"MPCSettings.torque_limit = \(1.0, 2.0, 3.0\): must be None, a finite"),
    ({"torque_limit": True}, r"MPCSettings.torque_limit = True: must be None"),
    ({"torque_rate_limit": float("inf")}, r"MPCSettings.torque_rate_limit = inf: must be None, a finite number > 0"),
    ({"torque_rate_limit": [[1.0] * 4]}, r"MPCSettings.torque_rate_limit = \[\[1.0, 1.0, 1.0, 1.0\]\]: must be"),
    ({"model": "exact"}, r"MPCSettings.model = 'exact': must be one of \['sdc', 'jacobian'\]"),
])
def test_bad_mpc_settings(kwargs, match):
    with pytest.raises(ValueError, match=match):
        MPCSettings(**kwargs)


def test_a_constrained_mpc_needs_a_limit():
    """The limits come with the robot (a scenario's [robot]), so the MPC built without any refuses."""
    with pytest.raises(ValueError, match=r"mpc: constrained = True needs a torque_limit or a torque_rate_limit"):
        MPC(MPCSettings(constrained=True), lambda y, yd: (np.eye(6), np.zeros((6, 4))), name="mpc")


@pytest.mark.parametrize("kwargs, match", [
    ({"q_y_min": 0.1, "q_y_max": 0.01}, r"q_y_min, q_y_max = 0.1, 0.01: must satisfy 0 < q_y_min < q_y_max"),
    ({"q_y_min": 0.0}, r"must satisfy 0 < q_y_min < q_y_max"),
    ({"q_y_min": 0.06}, r"TunedMPCSettings.Qy = 0.05: must lie in \[q_y_min, q_y_max\] = \[0.06, 0.1\]"),
    ({"forgetting": 1.0}, r"TunedMPCSettings.forgetting = 1.0: must lie in \(0, 1\)"),
    ({"forgetting": 0.0}, r"TunedMPCSettings.forgetting = 0.0: must lie in \(0, 1\)"),
    ({"nominal_error_std": -1.0}, r"TunedMPCSettings.nominal_error_std = -1.0: must be > 0"),
    ({"nominal_error_std": float("nan")}, r"TunedMPCSettings.nominal_error_std = nan: must be a finite number"),
    ({"Qy": 0.05 * np.eye(3)}, r"TunedMPCSettings.Qy = .*must be a scalar q_y_nominal > 0"),
])
def test_bad_tuned_settings(kwargs, match):
    with pytest.raises(ValueError, match=match):
        TunedMPCSettings(**kwargs)


def test_torque_bounds_are_stored_per_drive():
    s = MPCSettings(constrained=True, torque_limit=2, torque_rate_limit=(10, 20, 30, 40))
    assert s.torque_limit == (2.0, 2.0, 2.0, 2.0) and s.torque_rate_limit == (10.0, 20.0, 30.0, 40.0)
    assert hash(s) == hash(MPCSettings(constrained=True, torque_limit=2.0, torque_rate_limit=[10, 20, 30, 40]))


def test_matrix_weight_is_stored_immutably():
    s = MPCSettings(Qy=np.diag([0.05, 0.05, 0.1]))
    assert s.Qy == ((0.05, 0.0, 0.0), (0.0, 0.05, 0.0), (0.0, 0.0, 0.1))
    assert hash(s) == hash(MPCSettings(Qy=np.diag([0.05, 0.05, 0.1])))


@pytest.mark.parametrize("make", [
    lambda lin: MPC(MPCSettings(preview=True, horizon=4), lin),
    lambda lin: TunedMPC(TunedMPCSettings(), lin),
    lambda lin: StaticFeedback("K", np.zeros((4, 6)), np.zeros((4, 3))),
])
def test_bad_step_arguments(make, paper_linearise):
    c = make(paper_linearise)
    rows = c.horizon + 1
    with pytest.raises(ValueError, match=r"x has shape \(5,\): must be a finite \(6,\) state"):
        c.step(np.zeros(5), np.zeros((rows, 3)))
    with pytest.raises(ValueError, match=r"x has shape \(6,\): must be a finite"):
        c.step(np.full(6, np.nan), np.zeros((rows, 3)))
    with pytest.raises(ValueError, match=rf"r has shape \({rows + 1}, 3\): must be a finite \({rows}, 3\) window"):
        c.step(np.zeros(6), np.zeros((rows + 1, 3)))
    with pytest.raises(ValueError, match=rf"r has shape \({rows},\): must be a finite \({rows}, 3\)"):
        c.step(np.zeros(6), np.zeros(rows))


def test_bad_model_from_linearise():
    mpc = MPC(MPCSettings(), lambda y, yd: (np.eye(6), np.zeros((6, 3))))
    with pytest.raises(ValueError, match=r"model \(A, B\) has shapes .*must be finite \(6, 6\), \(6, 4\)"):
        mpc.step(np.zeros(6), np.zeros((2, 3)))
