"""Sensing from crank encoders: forward kinematics, the quantisation bound, the delay line."""

import numpy as np
import pytest

from robot import MujocoPlant
from robot.sensing import (
    DelayLine,
    Sensing,
    crank_angles,
    crank_jacobian,
    forward_kinematics,
    quantise,
)

RESOLUTION = 2 * np.pi / 2**14          # a 14-bit encoder


def test_exact_angles_recover_the_true_state(slide, random_states):
    """Without quantisation the state comes back to 1e-10 from a warm start 1 cm / 0.05 rad off."""
    sensing = Sensing(slide.kinematics, Ts=0.01)
    worst_pose = worst_rate = 0.0
    for y, yd in random_states[:50]:
        sensing.reset(y + np.array([0.01, -0.01, 0.05]))
        x = sensing.measure(crank_angles(slide.kinematics, y), crank_jacobian(slide.kinematics, y) @ yd)
        worst_pose = max(worst_pose, np.abs(x[:3] - y).max())
        worst_rate = max(worst_rate, np.abs(x[3:] - yd).max())
    assert worst_pose <= 1e-10
    assert worst_rate <= 1e-10


def test_crank_jacobian_is_the_derivative_of_the_crank_angles(slide, random_states):
    worst = 0.0
    for y, _ in random_states[:10]:
        h = 1e-6
        fd = np.column_stack([(crank_angles(slide.kinematics, y + h * e) - crank_angles(slide.kinematics, y - h * e))
                              / (2 * h) for e in np.eye(3)])
        worst = max(worst, np.abs(fd - crank_jacobian(slide.kinematics, y)).max())
    assert worst <= 1e-8


def test_quantisation_error_is_within_the_jacobian_bound(slide, random_states):
    """|dy_j| <= (res / 2) sum_i |J+_ji| (first order; 1 % for the second) and for the "rate" rule
    dy'_j <= (res / 2 Ts) sum_i |J+(y_m)_ji| + |(J+(y_m) - J+(y)) theta'|_j, exactly decomposed."""
    Ts, kin = 0.01, slide.kinematics
    sensing = Sensing(kin, Ts=Ts, resolution=RESOLUTION)
    pose_ratio, rate_ratio = [], []
    for y, yd in random_states:
        sensing.reset(y)
        rate = crank_jacobian(kin, y) @ yd
        x = sensing.measure(crank_angles(kin, y), rate)
        pinv_true = np.linalg.pinv(crank_jacobian(kin, y))
        pinv_meas = np.linalg.pinv(crank_jacobian(kin, x[:3]))
        pose_bound = RESOLUTION / 2 * np.abs(pinv_true).sum(axis=1)
        rate_bound = RESOLUTION / (2 * Ts) * np.abs(pinv_meas).sum(axis=1) + np.abs((pinv_meas - pinv_true) @ rate)
        pose_ratio.append(np.max(np.abs(x[:3] - y) / pose_bound))
        rate_ratio.append(np.max(np.abs(x[3:] - yd) / rate_bound))
    assert max(pose_ratio) <= 1.01
    assert max(rate_ratio) <= 1.0 + 1e-9
    assert max(pose_ratio) >= 0.3 and max(rate_ratio) >= 0.3         # the bound is not vacuous
    assert np.array_equal(quantise([0.49, 0.51, -1.49], 1.0), [0.0, 1.0, -1.0])


def test_difference_rule_is_the_backward_difference_of_measured_poses(slide, reference):
    kin, Ts = slide.kinematics, 0.01
    sensing = Sensing(kin, Ts=Ts, velocity="difference")
    sensing.reset(reference.y[199])
    errors, poses = [], [reference.y[199]]
    for k in range(200, 260):
        x = sensing.measure(crank_angles(kin, reference.y[k]), np.zeros(4))
        assert np.allclose(x[3:], (x[:3] - poses[-1]) / Ts, rtol=0, atol=1e-9)
        poses.append(x[:3])
        errors.append(np.abs(x[3:] - 0.5 * (reference.yd[k] + reference.yd[k - 1])).max())
    assert max(errors) <= 1e-4        # the backward difference is the mid-period velocity, O(Ts^2)


def test_delay_shifts_by_whole_periods_exactly():
    for periods in (0, 1, 3):
        line = DelayLine(periods)
        out = [line.push(np.array([float(k)])) for k in range(10)]
        assert [float(o[0]) for o in out] == [max(0.0, k - periods) for k in range(10)]


def test_delayed_sensing_of_mujoco_lags_by_its_periods(slide, reference):
    plant = MujocoPlant(slide)
    sensing = Sensing(slide.kinematics, Ts=0.01, delay=2)
    plant.reset(reference.y[300], reference.yd[300])
    sensing.reset(reference.y[300])
    truth, measured = [], []
    rng = np.random.default_rng(0)
    for _ in range(8):
        truth.append(np.concatenate(plant.state()))
        measured.append(sensing.measure(*plant.crank_state()))
        plant.step(rng.uniform(-0.3, 0.3, 4))
    # MuJoCo's soft loops: crank angles and platform pose agree to the loop violation (~1e-7 m),
    # rates to its rate (recorded: 4e-5 rad/s of psi' at 0.06 rad/s)
    error = np.abs(np.array(measured[2:]) - np.array(truth[:-2]))
    assert error[:, :3].max() <= 1e-6
    assert error[:, 3:].max() <= 1e-3 * np.abs(np.array(truth)[:, 3:]).max()
    assert np.array_equal(measured[0], measured[1])


@pytest.mark.parametrize(("kwargs", "message"), [
    ({"Ts": 0.0}, r"Ts = 0.0: must lie in \(0, inf\) s"),
    ({"resolution": 0.0}, r"encoder_resolution = 0.0: must lie in \(0, inf\) rad or be None"),
    ({"delay": -1}, r"periods = -1: must be a whole number >= 0"),
    ({"velocity": "filter"}, r"velocity = 'filter': must be one of \['rate', 'difference'\]"),
])
def test_bad_sensing_settings_are_rejected(slide, kwargs, message):
    settings = {"Ts": 0.01, **kwargs}
    with pytest.raises(ValueError, match=message):
        Sensing(slide.kinematics, **settings)


def test_forward_kinematics_refuses_angles_it_cannot_match(slide):
    with pytest.raises(ValueError, match="did not converge|out of reach"):
        forward_kinematics(slide.kinematics, np.array([3.0, -2.0, 1.0, 0.5]), np.zeros(3), max_iterations=5)
