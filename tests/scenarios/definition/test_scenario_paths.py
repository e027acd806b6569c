"""A scenario's own path: ``[trajectory] kind`` in TOML, a CSV file beside the scenario file,
the checks along the whole path against the scenario's robot (reach, singularity, torque),
the events the metrics need, and noise-free scenarios."""

from __future__ import annotations

import dataclasses
import os
import re

import numpy as np
import pytest

from robot import MovingSlide, MujocoPlant, PlantDifferences, SlideParameters
from robot.kinematics import Kinematics
from scenarios.definition.effort import drive_torques, needed_torque
from scenarios.definition.reference import scenario_reference
from scenarios.definition.settings import load_scenario, scenario_from_dict, shipped_scenarios
from scenarios.definition.trajectory import (
    CircleTrajectory,
    CsvTrajectory,
    LineTrajectory,
    STrajectory,
    WaypointsTrajectory,
)

WAYPOINTS = {"kind": "waypoints", "points": [[0.0, 0.0, 0.0], [0.03, 0.01, 0.1], [0.0, 0.03, -0.05]],
             "max_speed": 0.02, "max_angular_speed": 0.2}
QUIET = {"measurement": {"windows": [[1.0, 1.5]]}}  # inside every short path here
POSE = re.compile(r"at t = (\d+\.\d{3}) s \(segment '[^']+'\), pose \(x, y, psi\) = "
                  r"\((-?\d\.\d{4}) m, (-?\d\.\d{4}) m, (-?\d\.\d{4}) rad\)")


def _scenario(trajectory: dict, **rest):
    return scenario_from_dict({"name": "mine", "trajectory": trajectory, "disturbance": QUIET, **rest}, "mine.toml")


@pytest.mark.parametrize("table, cls", [
    ({}, STrajectory), ({"kind": "s", "radius": 0.03}, STrajectory), (WAYPOINTS, WaypointsTrajectory),
    ({"kind": "circle", "radius": 0.02, "psi_turn": 0.1}, CircleTrajectory),
    ({"kind": "line", "start": [0.0, 0.0, 0.0], "end": [0.02, 0.0, 0.1]}, LineTrajectory),
])
def test_the_kind_picks_the_trajectory(table, cls):
    scenario = _scenario(table)
    assert type(scenario.trajectory) is cls and scenario.trajectory.kind == (table.get("kind") or "s")
    assert dataclasses.asdict(scenario)["trajectory"]["kind"] == scenario.trajectory.kind


@pytest.mark.parametrize("table, message", [
    ({"kind": "circel"}, r"^mine.toml: trajectory.kind: unknown kind 'circel' \(did you mean 'circle'\?\); "
                         r"allowed: s, waypoints, csv, circle, line$"),
    ({"kind": "waypoints", "points": [[0, 0, 0]]}, r"^mine.toml: trajectory: points: must list at least 2"),
    ({"kind": "waypoints", "points": [[0, 0]]}, r"^mine.toml: trajectory.points\[0\]: expected a list of 3"),
    ({"kind": "line", "radius": 0.1}, r"^mine.toml: trajectory.radius: unknown key; allowed: start, end"),
    ({"kind": "csv"}, r"^mine.toml: trajectory.file: expected the path of a CSV file"),
    ({"kind": "csv", "file": "x.csv", "radius": 1}, r"^mine.toml: trajectory.radius: unknown key"),
])
def test_bad_trajectory_tables_name_the_field(table, message):
    with pytest.raises(ValueError, match=message):
        _scenario(table)


def test_a_path_out_of_reach_says_when_and_where_in_one_line():
    table = {**WAYPOINTS, "points": [[0.0, 0.0, 0.0], [0.3, 0.0, 0.0]]}
    with pytest.raises(ValueError) as caught:
        _scenario(table)
    message = str(caught.value)
    assert "\n" not in message and message.startswith("mine.toml: trajectory: waypoints trajectory at t = ")
    assert "(segment 'waypoint 1 -> 2')" in message and "is out of reach" in message
    t, *pose = map(float, POSE.search(message).groups())
    trajectory = WaypointsTrajectory(points=((0.0, 0.0, 0.0), (0.3, 0.0, 0.0)), max_speed=0.02)
    y = trajectory.evaluate(np.array([t]))[0][0]
    assert np.allclose(y, pose, atol=6e-5)
    kin = Kinematics(SlideParameters())
    with pytest.raises(ValueError):
        kin.margin(kin.solve(*y))
    earlier = trajectory.evaluate(np.array([t - 0.01]))[0][0]
    kin.margin(kin.solve(*earlier))   # the first pose out of reach is named


def test_a_path_near_a_singularity_names_its_worst_pose_against_the_scenario_robot():
    """The check uses the scenario's robot: a stricter min_margin refuses the same path."""
    table = {"kind": "line", "start": [0.0, 0.0, 0.0], "end": [0.06, 0.06, 0.3]}
    _scenario(table)
    strict = SlideParameters(min_margin=0.85)
    with pytest.raises(ValueError, match=r"line trajectory at t = .*: singularity margin 0.7\d\d, allowed >= 0.85$") as caught:
        _scenario(table, robot={"min_margin": 0.85})
    t = float(POSE.search(str(caught.value)).group(1))
    kin = Kinematics(strict)
    line = LineTrajectory(start=(0.0, 0.0, 0.0), end=(0.06, 0.06, 0.3))
    times = np.linspace(0.0, line.duration, 2001)
    margins = [kin.margin(kin.solve(*p)) for p in line.evaluate(times)[0]]
    assert t == pytest.approx(times[int(np.argmin(margins))], abs=0.011)   # the worst pose, to the check's step


def test_the_torques_of_a_turning_path_drive_mujoco_along_it():
    """The torque check's inverse dynamics (scenarios.definition.effort, eq. 36) on a path
    whose psi turns: MuJoCo, fed these torques open loop from the path's start, follows the
    line to 1 um and 10 urad, against 22 mm and 0.1 rad without them (the plant is MuJoCo's
    MJCF model, not the Pinocchio one the torques come from)."""
    line = LineTrajectory(start=(0.0, 0.0, 0.0), end=(0.02, 0.01, 0.1), rest=0.0, motion=1.0, ramp=0.5)
    Ts = 0.001
    ref = line.sample(Ts)
    slide = MovingSlide()
    u = drive_torques(slide.params, PlantDifferences(), ref)[0]
    plant = MujocoPlant(slide, control_period=Ts, timestep=Ts, integrator="rk4")
    plant.reset(ref.y[0], ref.yd[0])
    worst = np.zeros(2)
    for k in range(ref.t.size - 1):
        plant.step(0.5 * (u[k] + u[k + 1]))   # the torque at mid-step: second-order hold
        error = plant.state()[0] - ref.y[k + 1]
        worst = np.maximum(worst, (np.linalg.norm(error[:2]), abs(error[2])))
    assert worst[0] < 1e-6 and worst[1] < 1e-5


@pytest.mark.parametrize("repeat", [1, 2])
def test_a_path_needing_more_torque_than_the_limit_says_when_and_where(repeat):
    fast = {**WAYPOINTS, "max_speed": 0.5}
    trajectory = WaypointsTrajectory(points=tuple(map(tuple, WAYPOINTS["points"])), max_speed=0.5,
                                     max_angular_speed=0.2)
    reference = trajectory.sample(0.01)
    need = needed_torque(SlideParameters(), PlantDifferences(), reference)
    k = int(np.argmax(need))
    with pytest.raises(ValueError) as caught:
        _scenario(fast, robot={"torque_limit": float(need[k] / 2)})
    message = str(caught.value)
    assert "\n" not in message and f"robot.torque_limit = {float(need[k] / 2)!r}: the reference needs {need[k]:.4g} N m" in message
    assert trajectory.where(reference.t[k], reference.y[k]) in message
    _scenario(fast, robot={"torque_limit": float(need[k] * 1.01)}, repeat=repeat)
    if repeat == 2:   # the way back needs the same torques, met in reverse order
        with pytest.raises(ValueError, match=r"at t = \d+\.\d{3} s \(segment 'waypoint"):
            _scenario(fast, robot={"torque_limit": float(need[k] / 2)}, repeat=2)


# ----------------------------------------------------------------- CSV files beside the scenario
def _write(folder, rows, header="t,x,y,psi"):
    (folder / "data").mkdir(exist_ok=True)
    (folder / "data" / "path.csv").write_text("\n".join([header, *rows]) + "\n")
    (folder / "mine.toml").write_text('[trajectory]\nkind = "csv"\nfile = "data/path.csv"\nrest = 0.2\n'
                                      '[disturbance.measurement]\nwindows = [[0.3, 0.5]]\n')
    return folder / "mine.toml"


ROWS = [f"{t:.2f},{0.01 * t:.6f},0,{0.05 * t:.6f}" for t in np.arange(0.0, 2.0001, 0.05)]


def test_a_csv_path_is_read_relative_to_the_scenario_file(tmp_path, monkeypatch):
    path = _write(tmp_path, ROWS)
    monkeypatch.chdir("/")
    scenario = load_scenario(str(path))
    assert isinstance(scenario.trajectory, CsvTrajectory) and scenario.trajectory.file == "data/path.csv"
    assert scenario.trajectory.samples[3] == (0.15, 0.0015, 0.0, 0.0075) and scenario.trajectory.lines[0] == 2
    ref = scenario_reference(scenario)
    assert np.allclose(ref.y[0], 0.0) and np.allclose(ref.y[-1], (0.02, 0.0, 0.1))


@pytest.mark.parametrize("rows, header, message", [
    (ROWS[:3] + ["0.05,0,0,0"] + ROWS[3:], "t,x,y,psi",
     r"data/path.csv line 5: t = 0.05 s does not increase \(the sample before has t = 0.1 s\)"),
    (ROWS[:3] + ["0.15,0,zero,0"], "t,x,y,psi", r"data/path.csv line 5: expected 4 finite numbers t, x, y, psi, got '0.15,0,zero,0'"),
    (ROWS[:3] + ["0.15,0,nan,0"], "t,x,y,psi", r"data/path.csv line 5: expected 4 finite numbers"),
    (ROWS[:3] + ["0.15,0,0"], "t,x,y,psi", r"data/path.csv line 5: expected 4 finite numbers"),
    (ROWS, "time,x,y,psi", r"data/path.csv line 1: the header must be t,x,y,psi \(s, m, m, rad\), got 'time,x,y,psi'"),
    (ROWS[:1], "t,x,y,psi", r"data/path.csv: must hold at least 2 samples"),
    (ROWS[:3] + ["0.4,0,0,0"] + ROWS[9:], "t,x,y,psi",
     r"data/path.csv line 5: 0.3 s after the sample before, allowed <= 10 Ts = 0.1 s \(record faster\)"),
])
def test_bad_csv_files_name_the_line(tmp_path, rows, header, message):
    path = _write(tmp_path, rows, header)
    with pytest.raises(ValueError, match=rf"^{re.escape(str(path))}: trajectory: {message}"):
        load_scenario(str(path))


def test_a_missing_csv_file_names_the_field(tmp_path):
    path = _write(tmp_path, ROWS)
    os.remove(tmp_path / "data" / "path.csv")
    with pytest.raises(ValueError, match=r"trajectory.file: 'data/path.csv' does not exist \(looked for .*data/path.csv'\)"):
        load_scenario(str(path))


# ----------------------------------------------------------------- shipped examples, events
def test_the_shipped_user_paths_load_and_their_noise_bursts_fall_inside_the_motion():
    assert {"waypoints-demo", "csv-demo"} <= set(shipped_scenarios())
    for name, cls in (("waypoints-demo", WaypointsTrajectory), ("csv-demo", CsvTrajectory)):
        scenario = load_scenario(name)
        assert isinstance(scenario.trajectory, cls)
        ref = scenario_reference(scenario)
        assert np.ptp(ref.y[:, 2]) >= 0.19
        start, stop = scenario.trajectory.marks[0][0], scenario.trajectory.marks[-1][0]
        assert all(start < a < b < stop for a, b in scenario.disturbance.measurement.windows)
    demo = load_scenario("waypoints-demo").trajectory
    assert len(demo.changes) == len(demo.points) - 2


def test_the_reference_carries_the_changes_and_windows_of_every_traversal():
    scenario = _scenario(WAYPOINTS, repeat=3)
    once = scenario.trajectory.sample(0.01)
    ref = scenario_reference(scenario)
    period = once.t[-1] + 0.01
    (change,) = once.changes
    assert ref.changes == pytest.approx((change, period + once.t[-1] - change, 2 * period + change))
    assert ref.noise_windows == scenario.disturbance.measurement.windows
    for c in ref.changes:   # at each change the reference stands at the middle waypoint
        assert np.allclose(ref.y[int(round(c / 0.01))], WAYPOINTS["points"][1], atol=1e-9)


def test_noise_free_scenarios_load_without_the_tuned_mpc_setting():
    scenario = _scenario(WAYPOINTS, disturbance={"measurement": {"std": 0.0, "windows": []}})
    assert scenario.disturbance.measurement.std == 0.0 and scenario.controllers.mpc_tuned.nominal_error_std is None
