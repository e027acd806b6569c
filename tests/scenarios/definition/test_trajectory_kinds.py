"""The trajectory kinds besides the S: C2 continuity (finite differences across the joins),
speed limits, where they start and stop, their marks and their errors."""

from __future__ import annotations

import math

import numpy as np
import pytest

from scenarios.definition.trajectory import (
    KINDS,
    CircleTrajectory,
    CsvTrajectory,
    LineTrajectory,
    STrajectory,
    Trajectory,
    WaypointsTrajectory,
)

POINTS = ((0.0, 0.0, 0.0), (0.04, 0.02, 0.1), (0.0, 0.05, -0.1), (-0.01, 0.05, 0.25))
WAYPOINTS = WaypointsTrajectory(points=POINTS, max_speed=0.03, max_angular_speed=0.2, rest=0.4, dwell=0.3)


def _gerono(t: np.ndarray) -> np.ndarray:
    """A figure-eight (lemniscate of Gerono), psi swinging, along the minimum-jerk law over 4 s."""
    tau = np.clip(t / 4.0, 0.0, 1.0)
    p = tau**3 * (10 - 15 * tau + 6 * tau**2)
    return np.column_stack((0.04 * np.sin(2 * np.pi * p), 0.025 * np.sin(4 * np.pi * p), 0.1 * np.sin(2 * np.pi * p)))


GRID = np.arange(0.0, 4.0 + 1e-9, 0.02)
GERONO = tuple(map(tuple, np.column_stack((GRID, _gerono(GRID))).tolist()))
EXAMPLES: dict[str, Trajectory] = {
    "s": STrajectory(),
    "waypoints": WAYPOINTS,
    "csv": CsvTrajectory(file="gerono.csv", samples=GERONO),
    "circle": CircleTrajectory(radius=0.03, revolutions=1.25, psi_turn=0.2, motion=6.0),
    "line": LineTrajectory(start=(-0.02, 0.01, -0.1), end=(0.03, -0.02, 0.15)),
}


def test_every_kind_has_an_example():
    assert set(EXAMPLES) == set(KINDS) and all(isinstance(EXAMPLES[k], KINDS[k]) for k in KINDS)
    assert all(EXAMPLES[k].kind == k for k in KINDS)


def _steps(trajectory: Trajectory, dt: float) -> tuple[np.ndarray, ...]:
    t = np.arange(0.0, trajectory.duration + dt / 2, dt)
    return (t, *trajectory.evaluate(t))


@pytest.mark.parametrize("kind", sorted(set(KINDS) - {"s"}))
def test_c2_the_derivatives_are_the_finite_differences_and_y2_has_no_jump(kind):
    """Over the whole traversal (rests, joins and the motion's start and stop included) at
    0.1 ms: central differences of y give y' and of y' give y'' (to O(h^2)), and y'' moves by
    at most 2 % of its range between neighbouring samples. (The S is excluded: it is C1 in
    time, its y'' jumps by v^2 / R where its curvature does, at the line-arc joins.)"""
    h = 1e-4
    _, y, yd, ydd = _steps(EXAMPLES[kind], h)
    velocity, acceleration = np.abs(yd).max(axis=0) + 1e-12, np.abs(ydd).max(axis=0) + 1e-12
    assert np.all(np.abs((y[2:] - y[:-2]) / (2 * h) - yd[1:-1]) <= 1e-5 * velocity)
    assert np.all(np.abs((yd[2:] - yd[:-2]) / (2 * h) - ydd[1:-1]) <= 1e-3 * acceleration)
    assert np.all(np.abs(np.diff(ydd, axis=0)) <= 0.02 * acceleration)


def test_the_s_acceleration_jumps_only_at_its_line_arc_joins():
    h = 1e-4
    s = EXAMPLES["s"]
    t, _, _, ydd = _steps(s, h)
    jumps = t[1:][np.linalg.norm(np.diff(ydd, axis=0), axis=1) > 0.02 * np.abs(ydd).max()]
    joins = s.changes   # line -> arc, arc -> arc of the other turn, arc -> line
    assert len(jumps) == 3 and all(min(abs(j - m) for m in joins) <= h for j in jumps)


@pytest.mark.parametrize("kind", sorted(KINDS))
def test_rest_to_rest_and_at_rest_outside_the_motion(kind):
    trajectory = EXAMPLES[kind]
    start, stop = trajectory.marks[0][0], trajectory.marks[-1][0]
    assert stop <= trajectory.duration + 1e-12 and trajectory.marks[-1][1] == "stop"
    t = np.concatenate((np.linspace(0.0, start, 20), np.linspace(stop, trajectory.duration, 20)))
    y, yd, ydd = trajectory.evaluate(t)
    assert np.abs(yd).max() < 1e-9 and np.abs(ydd).max() < 1e-6
    assert np.allclose(y[:20], y[0]) and np.allclose(y[20:], y[-1])


@pytest.mark.parametrize("kind", ["waypoints", "csv", "circle", "line"])
def test_psi_varies(kind):
    y = EXAMPLES[kind].sample(0.01).y
    assert np.ptp(y[:, 2]) > 0.05


def test_sample_grid_and_marks_are_ordered():
    for trajectory in EXAMPLES.values():
        ref = trajectory.sample(0.01)
        assert np.allclose(np.diff(ref.t), 0.01) and ref.t[-1] <= trajectory.duration + 1e-9
        times = [t for t, _ in ref.marks]
        assert times == sorted(times) and ref.changes == tuple(times[1:-1])


# ----------------------------------------------------------------- waypoints
def test_waypoints_start_at_the_first_point_and_pass_every_one():
    ref = WAYPOINTS.sample(0.001)
    assert np.array_equal(ref.y[0], POINTS[0]) and np.allclose(ref.y[-1], POINTS[-1], atol=1e-12)
    for point in POINTS:
        assert np.min(np.linalg.norm(ref.y - point, axis=1)) < 1e-9
    # the platform moves along the straight segment between consecutive waypoints
    starts, T = WAYPOINTS.starts, WAYPOINTS.segment_times
    for i, (a, b) in enumerate(zip(POINTS, POINTS[1:])):
        inside = (ref.t > starts[i]) & (ref.t < starts[i] + T[i])
        step, offset = np.subtract(b, a), ref.y[inside] - a
        along = offset @ step / (step @ step)
        assert np.allclose(offset, along[:, None] * step, atol=1e-12)
        assert np.all(np.diff(along) > 0) and 0.0 < along.min() and along.max() < 1.0


def test_waypoints_respect_the_speed_limits_and_reach_them():
    """Each segment's binding limit is reached to 0.1 % (the time is the shortest possible)."""
    ref = WAYPOINTS.sample(0.0005)
    speed, rate = np.hypot(ref.yd[:, 0], ref.yd[:, 1]), np.abs(ref.yd[:, 2])
    assert speed.max() <= 0.03 * (1 + 1e-12) and rate.max() <= 0.2 * (1 + 1e-12)
    starts, T = WAYPOINTS.starts, WAYPOINTS.segment_times
    for i in range(len(T)):
        seg = (ref.t >= starts[i]) & (ref.t <= starts[i] + T[i])
        reached = max(speed[seg].max() / 0.03, rate[seg].max() / 0.2)
        assert 0.999 < reached <= 1 + 1e-12


def test_waypoints_c2_across_the_joins():
    """y, y', y'' just before and just after each waypoint's arrival and departure agree to
    what the peak jerk allows over the gap; y' = y'' = 0 there."""
    eps = 1e-7
    joins = [t for t, _ in WAYPOINTS.marks]
    before, after = (WAYPOINTS.evaluate(np.array(joins) + s) for s in (-eps, eps))
    jerk = 60 * np.abs(np.diff(WAYPOINTS.waypoints, axis=0)).max() / WAYPOINTS.segment_times.min() ** 3
    for b, a in zip(before, after):
        assert np.abs(a - b).max() <= 2 * jerk * eps
    assert np.abs(before[1]).max() <= jerk * eps**2 and np.abs(before[2]).max() <= 2 * jerk * eps


def test_waypoint_marks_name_departures_and_arrivals():
    labels = [label for _, label in WAYPOINTS.marks]
    assert labels == ["waypoint 1 -> 2", "at waypoint 2", "waypoint 2 -> 3", "at waypoint 3",
                      "waypoint 3 -> 4", "stop"]
    times = {label: t for t, label in WAYPOINTS.marks}
    assert times["waypoint 2 -> 3"] - times["at waypoint 2"] == pytest.approx(0.3)
    assert WAYPOINTS.duration == pytest.approx(times["stop"] + 0.4)
    no_dwell = WaypointsTrajectory(points=POINTS)
    assert len(no_dwell.changes) == len(POINTS) - 2   # one change at each intermediate waypoint


def test_waypoint_segment_time_is_computed_from_the_limits():
    """15/8 of the time at the limit: by the quintic's peak rate, computed here by sampling."""
    w = WaypointsTrajectory(points=((0.0, 0.0, 0.0), (0.03, 0.04, 0.0), (0.03, 0.04, 0.5)),
                            max_speed=0.05, max_angular_speed=0.25, rest=0.0)
    tau = np.linspace(0.0, 1.0, 100001)
    peak = np.max(30 * tau**2 * (1 - tau) ** 2)   # p' of 10 tau^3 - 15 tau^4 + 6 tau^5
    assert w.segment_times == pytest.approx([peak * 0.05 / 0.05, peak * 0.5 / 0.25], rel=1e-8)


@pytest.mark.parametrize("kwargs, message", [
    ({"points": ((0.0, 0.0, 0.0),)}, r"points: must list at least 2 waypoints \[x, y, psi\], got 1"),
    ({"points": ((0.0, 0.0, 0.0), (0.0, 0.0, 0.0))}, r"points\[1\]: repeats points\[0\]"),
    ({"points": ((0.0, 0.0, 0.0), (0.01, math.nan, 0.0))}, r"points\[1\].y = nan: must be finite"),
    ({"max_speed": 0.0}, r"max_speed = 0.0: must lie in \(0, inf\) m/s"),
    ({"max_angular_speed": -1.0}, r"max_angular_speed = -1.0: must lie in \(0, inf\) rad/s"),
    ({"rest": -0.1}, r"rest = -0.1: must lie in \[0, inf\) s"),
    ({"dwell": math.inf}, r"dwell = inf: must lie in \[0, inf\) s"),
])
def test_waypoint_settings_are_validated(kwargs, message):
    with pytest.raises(ValueError, match=message):
        WaypointsTrajectory(**{"points": POINTS, **kwargs})


# ----------------------------------------------------------------- circle, line
def test_circle_keeps_its_radius_and_turns_as_asked():
    c = EXAMPLES["circle"]
    ref = c.sample(0.001)
    assert np.allclose(np.hypot(ref.y[:, 0], ref.y[:, 1]), 0.03, atol=1e-15)
    angle = np.unwrap(np.arctan2(ref.y[:, 1], ref.y[:, 0]))
    assert angle[-1] - angle[0] == pytest.approx(2.5 * math.pi, rel=1e-9)
    assert ref.y[-1, 2] - ref.y[0, 2] == pytest.approx(0.2)
    assert c.marks == ((0.5, "circle"), (6.5, "stop")) and c.changes == ()


def test_line_goes_from_start_to_end_on_a_straight_line():
    line = EXAMPLES["line"]
    ref = line.sample(0.01)
    assert np.allclose(ref.y[0], line.start) and np.allclose(ref.y[-1], line.end)
    step = np.subtract(line.end, line.start)
    along = (ref.y - line.start) @ step / (step @ step)
    assert np.allclose(ref.y, np.array(line.start) + along[:, None] * step, atol=1e-15)


@pytest.mark.parametrize("cls, kwargs, message", [
    (CircleTrajectory, {"radius": 0.0}, r"radius = 0.0: must lie in \(0, inf\) m"),
    (CircleTrajectory, {"revolutions": 0.0}, r"revolutions = 0.0: must be finite and non-zero"),
    (CircleTrajectory, {"ramp": 5.0}, r"ramp = 5.0: must lie in \(0, motion / 2 = 4.0\] s"),
    (LineTrajectory, {"end": (0.0, 0.0, 0.0)}, r"end = \[0.0, 0.0, 0.0\]: must differ from start"),
    (LineTrajectory, {"start": (0.0, math.inf, 0.0)}, r"start.y = inf: must be finite"),
    (LineTrajectory, {"motion": -1.0}, r"motion = -1.0: must lie in \(0, inf\) s"),
])
def test_parametric_settings_are_validated(cls, kwargs, message):
    with pytest.raises(ValueError, match=message):
        cls(**kwargs)


# ----------------------------------------------------------------- csv (the data; the file: test_config)
def test_csv_passes_through_its_samples_and_is_clamped_at_rest():
    c = EXAMPLES["csv"]
    table = np.array(GERONO)
    y = c.evaluate(c.rest + table[:, 0])[0]
    assert np.allclose(y, table[:, 1:], atol=1e-15, rtol=0.0)
    assert np.abs(c.evaluate(np.array([c.rest, c.rest + c.motion]))[1]).max() == 0.0
    assert c.duration == pytest.approx(4.0 + 2 * 0.5)


def test_csv_resampling_follows_the_recorded_motion():
    """Between the 20 ms samples the spline stays within 1 um of the motion they sampled."""
    c = EXAMPLES["csv"]
    t = np.linspace(0.0, 4.0, 4001)
    assert np.abs(c.evaluate(c.rest + t)[0] - _gerono(t)).max() < 1e-6


def test_csv_times_must_increase_and_samples_be_close_enough():
    with pytest.raises(ValueError, match=r"^m.csv line 4: t = 0.1 s does not increase \(the sample before has "
                                         r"t = 0.2 s\); times must increase strictly$"):
        CsvTrajectory(file="m.csv", samples=((0.0, 0, 0, 0), (0.2, 0, 0, 0), (0.1, 0, 0, 0)), lines=(2, 3, 4))
    sparse = CsvTrajectory(file="m.csv", samples=((0.0, 0, 0, 0), (0.05, 0, 0, 0), (0.3, 0.01, 0, 0), (2.0, 0.01, 0, 0)),
                           lines=(2, 3, 5, 6))
    sparse.check_period(0.2)
    with pytest.raises(ValueError, match=r"^m.csv line 5: 0.25 s after the sample before, allowed <= 10 Ts = 0.1 s"):
        sparse.check_period(0.01)
