"""Ctrl-C during ``run`` or ``compare``: every recording written so far is complete and
readable (one row per completed step, blueprint, footer), what was done is printed, the exit
code is 130 and there is no traceback — wherever the interrupt lands: in the controller, in
MuJoCo's step, while a recording is being written, or in a real process."""

from __future__ import annotations

import json
import os
import re
import signal
import subprocess
import sys
import time
from pathlib import Path

import numpy as np
import pytest
from rerun.chunk import RrdReader

import scenarios.running.experiment
from controllers import StaticFeedback
from robot import MujocoPlant
from scenarios.cli.main import main
from scenarios.output.recording import META, SCALAR_SERIES, read_recording_summary, read_scalar_series

CONSOLE = Path(sys.executable).with_name("moving-slide")


def interrupt_on_call(monkeypatch: pytest.MonkeyPatch, owner: type, method: str, at: int) -> None:
    """Make ``owner.method`` raise KeyboardInterrupt (as Ctrl-C would) on its call number ``at``."""
    real, calls = getattr(owner, method), [0]

    def wrapped(self, *args, **kwargs):
        calls[0] += 1
        if calls[0] == at + 1:
            raise KeyboardInterrupt
        return real(self, *args, **kwargs)
    monkeypatch.setattr(owner, method, wrapped)


def sigint_while_recording(monkeypatch: pytest.MonkeyPatch) -> None:
    """Deliver a real SIGINT to this process as each recording starts being written."""
    real = scenarios.running.experiment.write_recording

    def wrapped(*args, **kwargs):
        os.kill(os.getpid(), signal.SIGINT)
        time.sleep(0.01)  # let the handler run while the file is still open
        return real(*args, **kwargs)
    monkeypatch.setattr(scenarios.running.experiment, "write_recording", wrapped)


def cpu_seconds(pid: int) -> float:
    """CPU time a process has used (Linux /proc): imports take ~1.6 s of it, whatever the load."""
    with open(f"/proc/{pid}/stat") as stat:
        fields = stat.read().rsplit(")", 1)[1].split()
    return (int(fields[11]) + int(fields[12])) / os.sysconf("SC_CLK_TCK")


def recorded_steps(path: Path) -> int:
    """The step count the recording's run document states."""
    chunk = next(c for c in RrdReader(path).stream() if c.entity_path == f"/{META}")
    (text,) = chunk.to_record_batch().column("TextDocument:text")[0].as_py()
    return int(re.search(r"\| steps \| (\d+) \|", text).group(1))


def assert_recordings_valid(folder: Path) -> dict[str, int]:
    """Every .rrd in ``folder`` complete, with a blueprint, one finite row per stated step;
    returns {file name: steps}. No half-written file is left behind."""
    assert not list(folder.glob(".*.partial"))
    steps = {}
    for path in sorted(folder.glob("*.rrd")):
        summary = read_recording_summary(path)
        assert summary["complete"] and summary["has_blueprint"], path.name
        steps[path.name] = n = recorded_steps(path)
        for entity in SCALAR_SERIES:
            assert summary["rows"].get(entity, 0) == n, (path.name, entity)
        if n:
            assert np.isfinite(read_scalar_series(path, "loop/violation")[1]).all(), path.name
    return steps


@pytest.mark.parametrize(("owner", "method"), [(StaticFeedback, "step"), (MujocoPlant, "step"),
                                               (MujocoPlant, "loop_violation")],
                         ids=["in-controller", "in-mujoco-step", "in-loop-violation"])
def test_ctrl_c_mid_step_keeps_the_completed_steps(owner: type, method: str, tmp_path: Path,
                                                   monkeypatch: pytest.MonkeyPatch,
                                                   capsys: pytest.CaptureFixture[str]) -> None:
    interrupt_on_call(monkeypatch, owner, method, at=50)
    out = tmp_path / "h2.rrd"
    assert main(["run", "paper-identical", "--controller", "h2", "--out", str(out), "--json"]) == 130
    captured = capsys.readouterr()
    assert captured.err.strip().splitlines() == [f"h2: interrupted; recording {out}"]
    data = json.loads(captured.out)
    assert (data["status"], data["steps"]) == ("interrupted", 50)
    assert assert_recordings_valid(tmp_path) == {"h2.rrd": 50}


def test_compare_stops_after_the_interrupted_run(tmp_path: Path, monkeypatch: pytest.MonkeyPatch,
                                                 capsys: pytest.CaptureFixture[str]) -> None:
    interrupt_on_call(monkeypatch, StaticFeedback, "step", at=120)  # h2, the third run
    assert main(["compare", "paper-identical", "--out", str(tmp_path)]) == 130
    captured = capsys.readouterr()
    progress = [re.sub(r"\(\d+\.\d+ s\)", "(T)", line) for line in captured.err.strip().splitlines()]
    assert progress == ["[#....] 1/5 mpc: completed (T)", "[##...] 2/5 mpc-tuned: completed (T)",
                        "[###..] 3/5 h2: interrupted (T)", f"recordings in {tmp_path}/"]
    assert "Traceback" not in captured.err
    lines = captured.out.splitlines()  # title, header, units, one row per run, blank, claims
    assert [row.split()[0] for row in lines[3:6]] == ["mpc", "mpc-tuned", "h2"] and lines[6] == ""
    assert "[holds]" in captured.out or "[FAILS]" in captured.out  # the MPC-only claims are checked
    assert assert_recordings_valid(tmp_path) == {
        "paper-identical-mpc-seed1.rrd": 901, "paper-identical-mpc-tuned-seed1.rrd": 901,
        "paper-identical-h2-seed1.rrd": 120}


def test_sigint_while_a_finished_run_is_recorded(tmp_path: Path, monkeypatch: pytest.MonkeyPatch,
                                                 capsys: pytest.CaptureFixture[str]) -> None:
    """The file is finished first; the run is reported as done, then compare stops."""
    sigint_while_recording(monkeypatch)
    assert main(["compare", "paper-identical", "--out", str(tmp_path)]) == 130
    err = capsys.readouterr().err.strip().splitlines()
    assert re.fullmatch(r"\[#\.\.\.\.\] 1/5 mpc: completed \(\d+\.\d+ s\)", err[0])
    assert err[1:] == ["moving-slide: interrupted; every recording written so far is complete"]
    assert assert_recordings_valid(tmp_path) == {"paper-identical-mpc-seed1.rrd": 901}


def test_second_sigint_while_an_interrupted_run_is_recorded(
        tmp_path: Path, monkeypatch: pytest.MonkeyPatch, capsys: pytest.CaptureFixture[str]) -> None:
    """Ctrl-C twice (the second while saving): the run is reported as interrupted, the file whole."""
    interrupt_on_call(monkeypatch, StaticFeedback, "step", at=30)
    sigint_while_recording(monkeypatch)
    out = tmp_path / "hinf.rrd"
    assert main(["run", "paper-identical", "--controller", "hinf", "--out", str(out)]) == 130
    captured = capsys.readouterr()
    assert captured.err.strip().splitlines() == [f"hinf: interrupted; recording {out}"]
    assert captured.out.splitlines()[2].split()[0] == "hinf" and captured.out.rstrip().endswith("interrupted")
    assert assert_recordings_valid(tmp_path) == {"hinf.rrd": 30}


def test_ctrl_c_in_real_processes(tmp_path: Path) -> None:
    """SIGINT to the console script: ``run`` mid-run, ``compare`` (repeat = 50) mid-first-run,
    and ``compare`` (repeat = 3) as its first recording is being written — all at once."""
    def scenario(name: str, repeat: int) -> str:
        (tmp_path / f"{name}.toml").write_text(f"repeat = {repeat}\n")
        return str(tmp_path / f"{name}.toml")

    jobs = {
        "run": ["run", scenario("long40", 40), "--controller", "h2", "--json",
                "--out", str(tmp_path / "run" / "h2.rrd")],
        "compare-mid-run": ["compare", scenario("long50", 50), "--out", str(tmp_path / "compare-mid-run")],
        "compare-first-file": ["compare", scenario("short", 3), "--out", str(tmp_path / "compare-first-file")],
    }
    processes = {}
    for key, argv in jobs.items():
        (tmp_path / key).mkdir()
        processes[key] = subprocess.Popen(
            [str(CONSOLE), *argv], stdout=subprocess.PIPE, stderr=subprocess.PIPE, text=True,
            stdin=subprocess.DEVNULL, env={**os.environ, "MOVING_SLIDE_CACHE": str(tmp_path / key / "cache")})
    start = time.monotonic()
    triggers = {  # when to press Ctrl-C
        "run": lambda: any((tmp_path / "run" / "cache").glob("*.json")),    # gains ready: stepping
        "compare-mid-run": lambda: cpu_seconds(processes["compare-mid-run"].pid) > 4.0,  # in mpc's run
        "compare-first-file": lambda: any((tmp_path / "compare-first-file").glob(".*.partial")),
    }
    settle = {"run": 1.0}  # seconds from the trigger to the signal
    armed: dict[str, float] = {}
    waiting = set(processes)
    while waiting and time.monotonic() - start < 120:
        now = time.monotonic()
        for key in sorted(waiting):
            if key not in armed and triggers[key]():
                armed[key] = now + settle.get(key, 0.0)
            if key in armed and now >= armed[key]:
                processes[key].send_signal(signal.SIGINT)
                waiting.discard(key)
        time.sleep(0.02)
    assert not waiting, f"never triggered: {waiting}"
    outputs = {key: p.communicate(timeout=120) for key, p in processes.items()}
    for key, process in processes.items():
        out, err = outputs[key]
        assert process.returncode == 130, (key, err)
        assert "Traceback" not in err, (key, err)
        assert_recordings_valid(tmp_path / key)

    out, err = outputs["run"]
    data = json.loads(out)
    assert data["status"] == "interrupted" and 0 < data["steps"] < 40 * 901
    assert err.strip().splitlines() == [f"h2: interrupted; recording {tmp_path / 'run' / 'h2.rrd'}"]
    assert assert_recordings_valid(tmp_path / "run") == {"h2.rrd": data["steps"]}

    lines = outputs["compare-mid-run"][1].strip().splitlines()
    assert re.fullmatch(r"\[#\.\.\.\.\] 1/5 mpc: interrupted \(\d+\.\d+ s\)", lines[0]), lines
    assert lines[1:] == [f"recordings in {tmp_path / 'compare-mid-run'}/"]
    (steps,) = assert_recordings_valid(tmp_path / "compare-mid-run").values()
    assert 0 < steps < 50 * 901

    # Ctrl-C came while the first file was written (or, if that was quick, in the second run)
    lines = outputs["compare-first-file"][1].strip().splitlines()
    files = assert_recordings_valid(tmp_path / "compare-first-file")
    assert re.fullmatch(r"\[#\.\.\.\.\] 1/5 mpc: completed \(\d+\.\d+ s\)", lines[0]), lines
    assert files["short-mpc-seed0.rrd"] == 3 * 901
    if len(files) == 1:
        assert lines[1:] == ["moving-slide: interrupted; every recording written so far is complete"]
    else:
        assert re.fullmatch(r"\[##\.\.\.\] 2/5 mpc-tuned: interrupted \(\d+\.\d+ s\)", lines[1]), lines
        assert 0 < files["short-mpc-tuned-seed0.rrd"] < 3 * 901 and len(files) == 2
