import numpy as np
import pytest
from scipy.integrate import cumulative_trapezoid

from robot import MovingSlide, SlideParameters
from scenarios.definition.trajectory import STrajectory

TS = 0.01
NOISE_WINDOWS = ((2.2, 3.2), (4.2, 5.2), (6.2, 7.2))


@pytest.fixture(scope="module")
def ref():
    return STrajectory().sample(TS)


def test_duration_and_shapes(ref):
    n = len(ref.t)
    assert ref.t[-1] == pytest.approx(9.0) and n == 901
    assert ref.y.shape == ref.yd.shape == ref.ydd.shape == (n, 3)
    assert ref.path.shape[1] == 2 and len(ref.path) >= 100
    assert np.allclose(np.diff(ref.t), TS)


def test_starts_and_ends_at_rest(ref):
    rest = (ref.t <= 0.5) | (ref.t >= 8.5)
    assert np.abs(ref.yd[rest]).max() < 1e-12
    assert np.abs(ref.ydd[rest]).max() < 1e-12
    assert np.allclose(ref.y[0, :2], ref.path[0]) and np.allclose(ref.y[-1, :2], ref.path[-1])


def test_continuous_with_bounded_acceleration(ref):
    assert np.abs(np.diff(ref.y, axis=0)).max() <= 0.041 * TS           # peak speed ~0.04 m/s
    assert np.abs(np.diff(ref.yd, axis=0)).max() <= 0.05 * TS           # acceleration <= 0.05 m/s^2
    assert np.all(ref.y[:, 2] == 0.0)


def test_derivatives_integrate_to_the_samples():
    """At 1 ms the trapezoid rule of ydd (which jumps by v^2/R at line-arc changes) gives yd,
    and that of yd gives y."""
    fine = STrajectory().sample(0.001)
    yd = cumulative_trapezoid(fine.ydd, fine.t, axis=0, initial=0.0)
    y = fine.y[0] + cumulative_trapezoid(fine.yd, fine.t, axis=0, initial=0.0)
    assert np.abs(yd - fine.yd).max() <= 1e-4
    assert np.abs(y - fine.y).max() <= 1e-7


def test_marks_are_ordered_and_noise_windows_fall_inside_the_motion(ref):
    times = [t for t, _ in ref.marks]
    labels = [label for _, label in ref.marks]
    assert labels == ["line 1", "arc 1", "arc 2", "line 2", "stop"]
    assert times == sorted(times) and times[0] == 0.5 and times[-1] == 8.5
    for start, end in NOISE_WINDOWS:
        assert times[0] < start < end < times[-1]
    speed = np.linalg.norm(ref.yd[:, :2], axis=1)
    inside = (ref.t > 2.2) & (ref.t < 7.2)
    assert speed[inside].min() > 0.03


def test_path_is_the_s_with_its_segment_lengths(ref):
    tr = STrajectory()
    assert tr.length == pytest.approx(2 * 0.03 + 2 * np.pi * 0.035)
    assert np.linalg.norm(np.diff(ref.path, axis=0), axis=1).sum() == pytest.approx(tr.length, rel=1e-4)
    # point symmetry about the centre
    assert np.allclose(ref.path + ref.path[::-1], 0.0, atol=1e-12)


def test_whole_path_in_reach_far_from_singularities(ref):
    margin = MovingSlide().singularity_margin(ref.y)
    assert margin.min() >= 0.85


def test_segment_out_of_reach_is_named():
    with pytest.raises(ValueError, match=r"^s trajectory at t = \d\.\d{3} s \(segment 'arc 1'\), pose \(x, y, psi\) = "
                                         r"\(0.1\d+ m, .* rad\): singularity margin 0.\d+, allowed >= 0.2$"):
        STrajectory(centre_x=0.068).check_reach(SlideParameters())
    with pytest.raises(ValueError, match=r"at t = 0.000 s \(segment 'line 1'\), .*: pose y = \[.*\] is out of reach"):
        STrajectory(centre_x=-0.2).check_reach(SlideParameters())


@pytest.mark.parametrize("field, value", [("radius", 0.0), ("motion", -1.0), ("line_length", float("nan"))])
def test_bad_settings_are_rejected(field, value):
    with pytest.raises(ValueError, match=rf"{field} = .*must lie in \(0, inf\)"):
        STrajectory(**{field: value})


def test_bad_sampling_time_is_rejected():
    with pytest.raises(ValueError, match=r"Ts = 0.0: must lie in \(0, 0.9\] s"):
        STrajectory().sample(0.0)
