"""Strict machine output: JSON without NaN / Infinity, its units, the resolved scenario that
makes the run again, the structured status; compare's subset and folder, the figure's title
and colours; synth's echo; model on a scenario's robot; progress on a terminal only."""

from __future__ import annotations

import dataclasses
import io
import json
import time
from pathlib import Path

import numpy as np
import pytest

from scenarios.cli import progress as progress_module
from scenarios.cli.main import main
from scenarios.definition.reference import scenario_reference
from scenarios.definition.settings import load_scenario, shipped_scenarios
from scenarios.output.report import UNITS, run_status, scenario_from_json
from scenarios.simulation.loop import PROGRESS_PERIOD
from scenarios.simulation.runlog import RunLog

SHORT = """
description = "a short S for the CLI tests"
seed = 4
[timing]
integrator = "implicitfast"
[trajectory]
motion = 2.0
ramp = 0.5
rest = 0.2
[disturbance.measurement]
std = 5e-5
windows = {windows}
[controllers.h2]
Qy = 0.07
[limits]
max_position_error = {limit}
"""


def strict(text: str) -> dict:
    def refuse(constant: str) -> None:
        raise ValueError(f"non-standard JSON constant {constant}")
    return json.loads(text, parse_constant=refuse)


def short_scenario(folder: Path, windows: str = "[[0.5, 1.0]]", limit: float = 0.02) -> Path:
    path = folder / "short.toml"
    path.write_text(SHORT.format(windows=windows, limit=limit))
    return path


class Terminal(io.StringIO):
    def isatty(self) -> bool:
        return True


def test_run_json_is_strict_with_units_status_and_the_resolved_scenario(tmp_path, capsys):
    toml = short_scenario(tmp_path)
    assert main(["run", str(toml), "--controller", "h2", "--out", str(tmp_path / "a.rrd"), "--json"]) == 0
    data = strict(capsys.readouterr().out)
    assert data["status"] == {"code": "completed", "t": pytest.approx(2.4 + 0.01), "reason": None}
    assert data["units"] == UNITS and data["units"]["rms_error"] == {"x": "m", "y": "m", "psi": "rad"}
    for key in data:  # every metric has its unit
        if key in ("rms_error", "max_error") or key.endswith(("_error", "_torque", "_rate", "_violation")):
            assert key in data["units"], key
    rebuilt = scenario_from_json(data["resolved_scenario"])
    assert rebuilt == load_scenario(str(toml))  # every field, after defaults
    assert data["resolved_scenario"]["controllers"]["h2"]["Qy"] == 0.07
    assert data["resolved_scenario"]["timing"]["integrator"] == "implicitfast"


def test_a_run_remade_from_its_json_alone_gives_the_same_numbers(tmp_path, capsys):
    toml = short_scenario(tmp_path)
    assert main(["run", str(toml), "--controller", "h2", "--out", str(tmp_path / "a.rrd"), "--json"]) == 0
    first = strict(capsys.readouterr().out)
    again = tmp_path / "again.toml"  # the JSON's scenario written back as a file, nothing else
    again.write_text(_toml(first["resolved_scenario"]))
    assert main(["run", str(again), "--controller", "h2", "--seed", str(first["seed"]),
                 "--out", str(tmp_path / "b.rrd"), "--json"]) == 0
    second = strict(capsys.readouterr().out)
    assert second["rms_error"] == first["rms_error"] and second["rms_torque"] == first["rms_torque"]


def _toml(table: dict, prefix: str = "") -> str:
    """A minimal TOML writer for the resolved scenario (numbers, strings, booleans, lists)."""
    scalars = {k: v for k, v in table.items() if not isinstance(v, dict)}
    tables = {k: v for k, v in table.items() if isinstance(v, dict)}
    lines = [f"[{prefix}]"] if prefix and scalars else []
    lines += [f"{k} = {json.dumps(v)}" for k, v in scalars.items()]
    for key, sub in tables.items():
        lines.append(_toml(sub, f"{prefix}.{key}" if prefix else key))
    return "\n".join(lines) + "\n"


def test_a_metric_without_steps_is_null_with_a_reason(tmp_path, capsys):
    toml = short_scenario(tmp_path, windows="[]")
    assert main(["run", str(toml), "--controller", "h2", "--out", str(tmp_path / "a.rrd"), "--json"]) == 0
    text = capsys.readouterr().out
    assert "NaN" not in text and "Infinity" not in text
    data = strict(text)
    assert data["burst_rms_torque_rate"] is None
    assert data["nulls"]["/burst_rms_torque_rate"] == "no step inside a noise window"
    assert np.isfinite(data["quiet_rms_torque_rate"])


def test_a_diverged_run_has_a_structured_status(tmp_path, capsys):
    toml = short_scenario(tmp_path, limit=1e-6)
    assert main(["run", str(toml), "--controller", "h2", "--out", str(tmp_path / "a.rrd"), "--json"]) == 3
    status = strict(capsys.readouterr().out)["status"]
    assert status["code"] == "diverged" and 0.0 <= status["t"] < 2.4
    assert status["reason"].startswith("position error") and "limits.max_position_error" in status["reason"]


def test_status_codes_of_interrupted_and_completed_logs():
    empty = np.zeros((0, 3))
    five = np.zeros((5, 3))
    log = RunLog(scenario="s", controller="h2", seed=0, Ts=0.01, t=np.arange(5) * 0.01, reference=five, y=five,
                 yd=five, measured=np.zeros((5, 6)), u=np.zeros((5, 4)), applied=np.zeros((5, 4)),
                 loop_violation=np.zeros(5), status="interrupted")
    assert run_status(log) == {"code": "interrupted", "t": pytest.approx(0.05), "reason": "interrupted by the user (Ctrl-C)"}
    done = dataclasses.replace(log, status="completed", t=np.zeros(0), reference=empty, y=empty, yd=empty,
                               measured=np.zeros((0, 6)), u=np.zeros((0, 4)), applied=np.zeros((0, 4)),
                               loop_violation=np.zeros(0))
    assert run_status(done) == {"code": "completed", "t": 0.0, "reason": None}


def test_compare_runs_a_subset_into_a_new_folder(tmp_path, capsys):
    toml = short_scenario(tmp_path)
    out = tmp_path / "new" / "nested"
    assert main(["compare", str(toml), "--controllers", "hinf,h2", "--out", str(out), "--json"]) == 0
    data = strict(capsys.readouterr().out)
    assert list(data["controllers"]) == ["hinf", "h2"]
    assert sorted(p.name for p in out.glob("*.rrd")) == ["short-h2-seed4.rrd", "short-hinf-seed4.rrd"]
    assert all(entry["status"]["code"] == "completed" for entry in data["controllers"].values())
    assert scenario_from_json(data["resolved_scenario"]) == load_scenario(str(toml))


@pytest.mark.parametrize(("argv", "message"), [
    (["--controllers", "h2,lqr"], "--controllers: controller 'lqr' is unknown"),
    (["--controllers", ","], "--controllers: give one or more of"),
])
def test_compare_refuses_a_bad_subset(tmp_path, capsys, argv, message):
    assert main(["compare", "paper-identical", "--out", str(tmp_path), *argv]) == 2
    err = capsys.readouterr().err.strip()
    assert message in err and len(err.splitlines()) == 1
    assert not list(tmp_path.glob("*.rrd"))


def test_compare_out_under_a_file_is_refused(tmp_path, capsys):
    blocker = tmp_path / "file"
    blocker.write_text("")
    assert main(["compare", "paper-identical", "--out", str(blocker / "sub")]) == 2
    assert "cannot create the folder" in capsys.readouterr().err


def test_the_figure_title_states_the_settings_and_colours_are_not_shared(tmp_path):
    pytest.importorskip("matplotlib")
    from scenarios.output.figure import comparison_figure
    from scenarios.running.experiment import compare

    scenario = load_scenario(str(short_scenario(tmp_path)))
    outcomes = compare(scenario, 4, None, ("h2", "hinf"))
    fig = comparison_figure(scenario, {n: o.log for n, o in outcomes.items()}, 4)
    title = fig._suptitle.get_text()
    assert "short, seed 4: Ts 0.01 s (implicitfast)" in title
    assert "h2: Qy 0.07, Qu 0.0001, a 0.25" in title and "hinf: Qy 0.05, Qu 0.0001, a 0.25" in title
    assert scenario.description not in title
    def data(ax):  # the plotted series, not the segment marks
        return [line for line in ax.get_lines() if not line.get_label().startswith("_")]
    error_lines = data(fig.axes[0])
    torque_lines = [line for ax in fig.axes[3:] for line in data(ax)]
    controller_colours = {line.get_color() for line in error_lines}
    drive_colours = {line.get_color() for line in torque_lines}
    assert len(controller_colours) == 2 and len(drive_colours) == 4
    assert not controller_colours & drive_colours
    # overlapping lines stay visible: each controller is half transparent with its own dashes / width
    assert all(line.get_alpha() < 1 for line in error_lines)
    assert len({(line.get_linestyle(), line.get_linewidth()) for line in error_lines}) == 2
    assert len({line.get_linestyle() for line in data(fig.axes[3])}) == 4
    import matplotlib.pyplot as plt
    plt.close(fig)


def test_synth_json_echoes_its_inputs(capsys):
    assert main(["synth", "--method", "h2", "--qy", "0.06", "--qu", "2e-4", "--a", "0.5", "--json"]) == 0
    data = strict(capsys.readouterr().out)
    assert (data["plant"], data["qy"], data["qu"], data["a"]) == ("paper", 0.06, 2e-4, 0.5)
    assert data["wall_s"] > 0 and data["method"] == "h2"


def test_synth_refuses_a_scenario_with_the_paper_plant(capsys):
    assert main(["synth", "--plant", "paper", "--scenario", "paper-best", "--json"]) == 2
    err = capsys.readouterr().err.strip()
    assert "--scenario 'paper-best': has no effect with --plant paper" in err and len(err.splitlines()) == 1


def test_model_on_a_scenario_with_a_modified_robot(tmp_path, capsys):
    toml = tmp_path / "heavy.toml"
    toml.write_text("[robot]\nplatform_mass = 3.0\n")
    assert main(["model", "--scenario", str(toml), "--json"]) == 0
    heavy = strict(capsys.readouterr().out)
    assert main(["model", "--json"]) == 0
    nominal = strict(capsys.readouterr().out)
    assert heavy["scenario"] == "heavy" and nominal["scenario"] is None
    assert heavy["parameters"]["platform_mass"] == 3.0
    # a heavier platform: smaller velocity response to the same torques (B's velocity rows)
    assert np.abs(heavy["B"][3][0]) < np.abs(nominal["B"][3][0])
    assert main(["model", "--scenario", str(toml)]) == 0
    assert "of scenario heavy" in capsys.readouterr().out


def test_progress_is_a_percentage_on_a_terminal_only():
    clock = iter([0.0, 0.5, 2.1, 2.2, 4.3]).__next__
    terminal = Terminal()
    report = progress_module.Progress("mpc", terminal, period=2.0, clock=clock)
    for done in (10, 50, 60, 90):
        report(done, 100)
    report.finish()
    assert terminal.getvalue() == "\rmpc:  50.0 %\rmpc:  90.0 %\r\033[K"
    pipe = io.StringIO()
    quiet = progress_module.Progress("mpc", pipe, period=0.0)
    quiet(50, 100)
    quiet.finish()
    assert pipe.getvalue() == ""


def test_elapsed_is_shown_only_for_a_job_longer_than_its_threshold():
    terminal = Terminal()
    with progress_module.elapsed("model", terminal, after=0.05):
        time.sleep(0.2)
    assert "\rmodel ... 0 s" in terminal.getvalue()
    fast = Terminal()
    with progress_module.elapsed("model", fast, after=5.0):
        pass
    assert fast.getvalue() == ""


def test_a_run_shows_its_percentage_on_a_terminal_stderr(tmp_path, capsys, monkeypatch):
    toml = short_scenario(tmp_path)
    monkeypatch.setattr(progress_module, "PERIOD", 0.0)
    terminal = Terminal()
    monkeypatch.setattr("sys.stderr", terminal)
    assert main(["run", str(toml), "--controller", "h2", "--out", str(tmp_path / "a.rrd"), "--json"]) == 0
    strict(capsys.readouterr().out)  # stdout stays clean JSON
    shown = terminal.getvalue()
    steps = scenario_reference(load_scenario(str(toml))).t.size
    expected = "".join(f"\rh2: {100 * k / steps:5.1f} %" for k in range(0, steps, PROGRESS_PERIOD))
    assert shown.startswith(expected + "\r\033[K") and steps == 241  # a line every 100 steps


@pytest.mark.parametrize("name", shipped_scenarios())
def test_every_shipped_scenario_survives_the_json_round_trip(name):
    from scenarios.output.report import scenario_json
    scenario = load_scenario(name)
    text = json.dumps(scenario_json(scenario), allow_nan=False)  # no inf (no torque limit), no NaN
    assert scenario_from_json(strict(text)) == scenario
