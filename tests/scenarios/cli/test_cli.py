"""The CLI as a user drives it: tables and JSON on stdout, one-line errors without a
traceback, the exit code saying how the run ended."""

from __future__ import annotations

import json
import subprocess
import sys

import numpy as np
import pytest

from scenarios.cli.main import main


def test_run_json_and_recording(tmp_path, capsys):
    out = tmp_path / "h2.rrd"
    assert main(["run", "paper-identical", "--controller", "h2", "--out", str(out), "--json"]) == 0
    data = json.loads(capsys.readouterr().out)
    assert data["scenario"] == "paper-identical" and data["controller"] == "h2"
    assert set(data["rms_error"]) == {"x", "y", "psi"} and data["recording"] == str(out)
    assert out.stat().st_size > 10_000


def test_compare_json_has_every_controller_and_the_claims(tmp_path, capsys):
    assert main(["compare", "paper-identical", "--out", str(tmp_path), "--json"]) == 0
    data = json.loads(capsys.readouterr().out)
    assert list(data["controllers"]) == ["mpc", "mpc-tuned", "h2", "hinf", "anisotropic"]
    for entry in data["controllers"].values():
        for key in ("rms_error", "max_error", "rms_torque", "rms_torque_rate", "wall_s", "recording"):
            assert key in entry
    assert len(data["claims"]) == 5
    assert all({"id", "claim", "holds", "evidence", "numbers"} <= set(c) for c in data["claims"])
    assert all(entry["split"]["lag_rms_position"] > 0 for entry in data["controllers"].values())
    assert len(list(tmp_path.glob("*.rrd"))) == 5


@pytest.mark.parametrize(
    ("argv", "message"),
    [
        (["run", "paper-identicl", "--controller", "h2"], "did you mean 'paper-identical'"),
        (["run", "paper-identical", "--controller", "lqr"], "controller 'lqr' is unknown"),
        (["run", "paper-identical", "--controller", "h2", "--seed", "x"], "--seed: invalid int value"),
        (["run", "paper-identical", "--controller", "h2", "--seed", "-3"], "--seed: must be an integer >= 0"),
        (["run", "paper-identical", "--controller", "h2", "--out", "/no/such/dir/a.rrd"], "does not exist"),
        (["compare", "paper-identical", "--out", "/dev/null/dir"], "cannot create the folder"),
        (["synth", "--method", "h2", "--qy", "-1"], "Qy"),
    ],
)
def test_bad_options_are_one_line(argv, message, capsys):
    assert _exit_code(argv) == 2
    err = capsys.readouterr().err.strip()
    assert message in err and len(err.splitlines()) == 1 and "Traceback" not in err


def _exit_code(argv: list[str]) -> int:
    """main's return value, or argparse's exit code for a usage error."""
    try:
        return main(argv)
    except SystemExit as stop:
        return int(stop.code)


def test_no_traceback_from_the_console_script(tmp_path):
    bad = tmp_path / "bad.toml"
    bad.write_text("[disturbance.measurement]\nstd = -1.0\n")
    done = subprocess.run([sys.executable, "-m", "scenarios", "run", str(bad), "--controller", "h2"],
                          capture_output=True, text=True, cwd=tmp_path)
    assert done.returncode == 2
    assert done.stderr.strip().splitlines() == [
        f"moving-slide: error: {bad}: disturbance.measurement: std: must be a finite number >= 0, got -1.0"]


def test_synth_on_the_model_plant_gives_the_gain_the_runs_use(capsys):
    from scenarios.definition.settings import load_scenario
    from scenarios.simulation.gains import scenario_gains

    assert main(["synth", "--method", "hinf", "--plant", "model", "--scenario", "paper-best",
                 "--qy", "0.7", "--qu", "5e-5", "--json"]) == 0
    data = json.loads(capsys.readouterr().out)
    used = scenario_gains(load_scenario("paper-best"), "hinf")
    assert data["status"] == "optimal"
    assert np.allclose(np.array(data["Kx"]), used.Kx, rtol=1e-9, atol=0.0)
    assert abs(data["norms"]["hinf"] - data["gamma"]) <= 1e-4 * data["gamma"]


def test_compare_draws_the_figure(tmp_path, capsys):
    figure = tmp_path / "fig3.png"
    assert main(["compare", "paper-identical", "--out", str(tmp_path), "--figure", str(figure)]) == 0
    assert figure.read_bytes()[:8] == b"\x89PNG\r\n\x1a\n" and figure.stat().st_size > 50_000
    assert "figure: " in capsys.readouterr().err
