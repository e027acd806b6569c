"""Issue 14's eight classes, each closed where it is decided; one-line bad inputs of every class
are in ``bad_inputs.CASES`` (printed by ``print_bad_inputs.py``), the behaviours here:

1. work without bounds: the budget bounds follow from the stated costs (``budget.py``);
2. overflow: a step that overflows ends the run as diverged, no RuntimeWarning escapes;
3. signals: SIGTERM and SIGHUP as Ctrl-C (recording complete, exit 128 + signal); a closed
   stdout or stderr costs no file and never corrupts the JSON;
4. outputs: a baseline of the same name gets its own recordings; a failed rename names the
   whole file; no temporary is left behind;
5. late checks: a compare that fails in the middle prints the runs that finished;
6. look-alikes: an unreadable file is bad input (exit 2);
7. the cache: a gain renamed to another method's key is not used;
8. kernels: last-bit differences of the averaged model give one cache key.
"""

from __future__ import annotations

import json
import os
import signal
import subprocess
import sys
import time
import warnings
from pathlib import Path

import numpy as np
import pytest

import scenarios.running.experiment as experiment
from scenarios.cli.main import main
from scenarios.definition import budget
from scenarios.definition.settings import load_scenario, scenario_from_dict
from scenarios.output.recording import read_recording_summary
from scenarios.simulation import gains

CONSOLE = Path(sys.executable).with_name("moving-slide")
SHORT = "[trajectory]\nmotion = 2.0\nramp = 0.5\nrest = 0.2\n[disturbance.measurement]\nwindows = []\n"


def _write(tmp: Path, name: str, text: str) -> Path:
    path = tmp / f"{name}.toml"
    path.write_text(text)
    return path


# --- class 1 ---------------------------------------------------------------------------

def test_budget_bounds_follow_from_the_stated_costs() -> None:
    """The horizon bound is where the MPC's matrices reach the memory budget, the time bound
    where the estimated compute reaches the time budget (nothing typed in twice)."""
    n = budget.max_horizon()
    assert budget.MPC_MATRICES * 8 * (3 * n) ** 2 <= budget.MEMORY_BUDGET_BYTES
    assert budget.MPC_MATRICES * 8 * (3 * (n + 1)) ** 2 > budget.MEMORY_BUDGET_BYTES
    paper = load_scenario("paper-best")
    steps = paper.duration / paper.timing.Ts
    assert budget.estimated_run_s(steps, paper.timing.substeps, paper.controllers.mpc.horizon) < 10
    budget.check_run_budget(steps, paper.timing.substeps, paper.controllers.mpc.horizon)
    with pytest.raises(ValueError, match="3600 s"):
        budget.check_run_budget(steps, paper.timing.substeps, 3000)


# --- class 2 ---------------------------------------------------------------------------

def test_huge_torques_give_metrics_without_warnings(tmp_path: Path, monkeypatch) -> None:
    from controllers.mpc import MPC

    real = MPC.step
    monkeypatch.setattr(MPC, "step", lambda self, x, r: real(self, x, r) * 1e306)
    scenario = scenario_from_dict({"name": "huge", "trajectory": {"motion": 2.0, "ramp": 0.5},
                                   "disturbance": {"measurement": {"windows": []}}}, "huge")
    with warnings.catch_warnings():
        warnings.simplefilter("error")
        outcome = experiment.run_one(scenario, "mpc", 1, None)
    assert "exceeds limits.max_torque" in outcome.log.status


def test_a_step_that_overflows_ends_the_run_as_diverged(tmp_path: Path, monkeypatch) -> None:
    from controllers.mpc import MPC

    real = MPC.step

    def overflowing(self, x, r):
        return np.full(4, 1e308) * real(self, x, r).size  # overflows: FloatingPointError
    monkeypatch.setattr(MPC, "step", overflowing)
    scenario = scenario_from_dict({"name": "overflow", "trajectory": {"motion": 2.0, "ramp": 0.5},
                                   "disturbance": {"measurement": {"windows": []}}}, "overflow")
    with warnings.catch_warnings():
        warnings.simplefilter("error")  # any RuntimeWarning fails the test
        outcome = experiment.run_one(scenario, "mpc", 1, tmp_path / "o.rrd")
    assert outcome.log.status.startswith("diverged at t = 0.00 s: non-finite value"), outcome.log.status
    assert read_recording_summary(tmp_path / "o.rrd")["rows"].get("torque/u1", 0) == outcome.log.steps == 0


# --- class 3 ---------------------------------------------------------------------------

def _cpu_seconds(pid: int) -> float:
    with open(f"/proc/{pid}/stat") as stat:
        fields = stat.read().rsplit(")", 1)[1].split()
    return (int(fields[11]) + int(fields[12])) / os.sysconf("SC_CLK_TCK")


@pytest.mark.parametrize("number", [signal.SIGTERM, signal.SIGHUP], ids=["SIGTERM", "SIGHUP"])
def test_sigterm_and_sighup_stop_like_ctrl_c(number: int, tmp_path: Path) -> None:
    toml = _write(tmp_path, "long", "repeat = 30\n")
    out = tmp_path / "r.rrd"
    process = subprocess.Popen([str(CONSOLE), "run", str(toml), "--controller", "mpc", "--json",
                                "--out", str(out)], stdout=subprocess.PIPE, stderr=subprocess.PIPE,
                               stdin=subprocess.DEVNULL, text=True)
    start = time.monotonic()
    while _cpu_seconds(process.pid) < 4.0 and time.monotonic() - start < 60:  # imports ~1.6 s
        time.sleep(0.05)
    process.send_signal(number)
    stdout, stderr = process.communicate(timeout=60)
    assert process.returncode == 128 + number, stderr
    assert "Traceback" not in stderr
    data = json.loads(stdout)
    assert data["status"]["code"] == "interrupted" and 0 < data["steps"] < 30 * 901
    assert read_recording_summary(out)["rows"]["torque/u1"] == data["steps"]
    assert not list(tmp_path.glob(".*.partial"))


def test_closed_or_broken_stdout_and_stderr_cost_no_file(tmp_path: Path) -> None:
    toml = _write(tmp_path, "short", SHORT)
    env = {**os.environ, "MOVING_SLIDE_CACHE": str(tmp_path / "cache")}
    # stdout closed: the recording is still written, exit code of the run
    closed = subprocess.run(f"'{CONSOLE}' run '{toml}' --controller mpc --out '{tmp_path}/a.rrd' >&-",
                            shell=True, capture_output=True, text=True, env=env, timeout=120)
    assert closed.returncode == 0 and "Traceback" not in closed.stderr, closed.stderr
    assert read_recording_summary(tmp_path / "a.rrd")["rows"]["torque/u1"] > 0
    # stderr closed: stdout holds exactly the JSON
    quiet = subprocess.run(f"'{CONSOLE}' run '{toml}' --controller mpc --json --out '{tmp_path}/b.rrd' 2>&-",
                           shell=True, capture_output=True, text=True, env=env, timeout=120)
    assert quiet.returncode == 0
    assert json.loads(quiet.stdout)["status"]["code"] == "completed"
    # a broken pipe after 10 bytes: the figure and all recordings are there
    pytest.importorskip("matplotlib")
    piped = subprocess.run(f"set -o pipefail; '{CONSOLE}' compare '{toml}' --out '{tmp_path}' "
                           f"--figure '{tmp_path}/f.png' | head -c 10", shell=True, executable="/bin/bash",
                           capture_output=True, text=True, env=env, timeout=300)
    assert piped.returncode in (0, 3) and "Traceback" not in piped.stderr, piped.stderr
    assert (tmp_path / "f.png").stat().st_size > 0
    assert len(list(tmp_path.glob("short-*-seed0.rrd"))) == 5


# --- class 4 ---------------------------------------------------------------------------

@pytest.mark.filterwarnings("error::RuntimeWarning")
def test_a_baseline_of_the_same_name_gets_its_own_recordings(tmp_path: Path, capsys) -> None:
    base = _write(tmp_path, "base", 'name = "same"\n' + SHORT)
    main_file = _write(tmp_path, "main", f'name = "same"\nbaseline = "{base}"\n'
                       + SHORT.replace("motion = 2.0", "motion = 2.5"))
    code = main(["compare", str(main_file), "--out", str(tmp_path), "--json"])
    assert code in (0, 3)
    recordings = sorted(p.name for p in tmp_path.glob("*.rrd"))
    assert len(recordings) == 10 and "same-baseline-h2-seed0.rrd" in recordings
    data = json.loads(capsys.readouterr().out)
    ours = {read_recording_summary(Path(o["recording"]))["rows"]["torque/u1"]
            for o in data["controllers"].values()}  # the JSON points at the scenario's runs
    theirs = {read_recording_summary(p)["rows"]["torque/u1"] for p in tmp_path.glob("same-baseline-*.rrd")}
    assert ours == {round(load_scenario(str(main_file)).duration / 0.01) + 1}
    assert theirs == {round(load_scenario(str(base)).duration / 0.01) + 1} != ours


def test_a_failed_rename_names_the_whole_file_and_temporaries_never_stay(tmp_path: Path, monkeypatch) -> None:
    from scenarios.definition import files

    def refuse(source, target):
        raise OSError(18, "Invalid cross-device link")
    monkeypatch.setattr(files.os, "replace", refuse)
    scenario = scenario_from_dict({"name": "rename", "trajectory": {"motion": 2.0, "ramp": 0.5},
                                   "disturbance": {"measurement": {"windows": []}}}, "rename")
    with pytest.raises(OSError, match=r"the whole file is at .*\.rename-mpc\.rrd\.[0-9a-f]{8}\.partial"):
        experiment.run_one(scenario, "mpc", 0, tmp_path / "rename-mpc.rrd")
    (partial,) = tmp_path.glob(".*.partial")
    assert read_recording_summary(partial)["rows"]["torque/u1"] > 0
    monkeypatch.undo()

    def fail_midway(temporary: Path) -> None:
        temporary.write_text("half")
        raise OSError(28, "No space left on device")
    with pytest.raises(OSError):
        files.write_atomically(tmp_path / "cache.json", fail_midway)
    assert sorted(p.name for p in tmp_path.iterdir()) == [partial.name]


# --- class 5 ---------------------------------------------------------------------------

def test_a_compare_failing_midway_prints_the_finished_runs(tmp_path: Path, monkeypatch, capsys) -> None:
    real = experiment.run_one

    def failing(scenario, controller, *args, **kwargs):
        if controller == "h2":
            raise OSError(28, "No space left on device")
        return real(scenario, controller, *args, **kwargs)
    monkeypatch.setattr(experiment, "run_one", failing)
    toml = _write(tmp_path, "short", SHORT)
    assert main(["compare", str(toml), "--out", str(tmp_path)]) == 1
    captured = capsys.readouterr()
    rows = [line.split()[0] for line in captured.out.splitlines()[2:]]
    assert rows == ["mpc", "mpc-tuned"], captured.out
    assert "No space left on device" in captured.err


# --- class 6 ---------------------------------------------------------------------------

def test_an_unreadable_file_is_bad_input(tmp_path: Path, monkeypatch, capsys) -> None:
    toml = _write(tmp_path, "secret", SHORT)
    real = os.access
    monkeypatch.setattr(os, "access", lambda path, mode: False if Path(path) == toml else real(path, mode))
    assert main(["run", str(toml), "--controller", "h2"]) == 2
    assert capsys.readouterr().err.strip() == (f"moving-slide: error: scenario file {str(toml)!r} "
                                               f"cannot be read (permission denied)")


# --- class 7 ---------------------------------------------------------------------------

def test_a_gain_renamed_to_another_methods_key_is_not_used(tmp_path: Path, monkeypatch) -> None:
    monkeypatch.setenv("MOVING_SLIDE_CACHE", str(tmp_path))
    scenario = load_scenario("paper-identical")
    hinf = gains.scenario_gains(scenario, "hinf")
    h2 = gains.scenario_gains(scenario, "h2")
    h2_file = tmp_path / f"{gains.design_key(scenario, 'h2')}.json"
    hinf_file = tmp_path / f"{gains.design_key(scenario, 'hinf')}.json"
    forged = json.loads(hinf_file.read_text())
    forged["method"] = "h2"
    h2_file.write_text(json.dumps(forged))        # renamed, method edited: its stored key differs
    assert np.array_equal(gains.scenario_gains(scenario, "h2").Kx, h2.Kx)
    forged["key"] = h2_file.stem.removeprefix("h2-")
    h2_file.write_text(json.dumps(forged))        # the key edited too: the Riccati optimum refuses it
    assert np.allclose(gains.scenario_gains(scenario, "h2").Kx, h2.Kx, rtol=1e-5)
    genuine = json.loads(h2_file.read_text())     # synthesised again and stored: accepted
    assert genuine["key"] == h2_file.stem.removeprefix("h2-")
    relabelled = dict(genuine, method="hinf", key=hinf_file.stem.removeprefix("hinf-"))
    hinf_file.write_text(json.dumps(relabelled))  # an H2 gain as H-inf: not below the Riccati gain
    assert np.allclose(gains.scenario_gains(scenario, "hinf").Kx, hinf.Kx, rtol=1e-3)


def test_the_riccati_certificate_is_the_h2_design() -> None:
    """The cheap check agrees with the LMI design it certifies (two algorithms, one optimum)."""
    scenario = load_scenario("paper-identical")
    plant = gains.model_plant(scenario, 0.05, 1e-4)
    from synthesis.statefbk import design
    lmi = design(plant, "h2", 0.0)
    Kx, optimum = gains._riccati_h2(plant)
    assert np.allclose(lmi.Kx, Kx, rtol=1e-4, atol=1e-6 * np.abs(Kx).max())
    assert abs(lmi.norms["h2"] - optimum) <= 1e-6 * optimum


# --- class 8 ---------------------------------------------------------------------------

def test_last_bit_differences_of_the_averaged_model_give_one_key(monkeypatch) -> None:
    """Kernels differ by up to 4e-19 in A and 6e-17 in B (measured with OPENBLAS_CORETYPE =
    SkylakeX, Haswell, Sandybridge, Prescott); rounded, the design problem and its key agree."""
    scenario = load_scenario("paper-identical")
    A, B = gains._averaged((scenario.trajectory, scenario.robot, scenario.timing.Ts))
    rng = np.random.default_rng(3)
    for _ in range(5):
        dA = A + rng.choice([-1, 0, 1], A.shape) * 4.34e-19
        dB = B + rng.choice([-1, 0, 1], B.shape) * 5.55e-17
        assert np.array_equal(gains.rounded(dA), gains.rounded(A))
        assert np.array_equal(gains.rounded(dB), gains.rounded(B))
    rounded_A = gains.rounded(A)
    assert np.abs(rounded_A - A).max() <= 0.5e-12 * np.abs(A).max() * 10
