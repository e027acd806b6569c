"""Lazy imports, checked in fresh interpreters (``sys.modules`` after the call): ``--help`` and
``synth`` import neither MuJoCo nor Rerun, a ``run`` whose gain is cached imports no cvxpy,
and a run without a recording imports no Rerun. (How long they take is measured in
``benchmarks/run.py``, ``cli_import_s``, not here.)"""

from __future__ import annotations

import json
import os
import subprocess
import sys
import textwrap
from pathlib import Path

import pytest

ROOT = Path(__file__).resolve().parents[3]
HEAVY = ("mujoco", "rerun", "cvxpy", "pinocchio")
SHORT = """
description = "lazy-import test: a 1.2 s S"
seed = 1
[trajectory]
rest = 0.1
motion = 1.0
ramp = 0.25
[disturbance.measurement]
windows = [[0.5, 0.7]]
"""

PROBE = textwrap.dedent('''
    import json, sys
    report = sys.argv[1]
    code = None
    try:
        exec(sys.argv[2])
    except SystemExit as stop:   # --help
        code = stop.code
    with open(report, "w") as out:
        json.dump({"code": code, "heavy": sorted(m for m in HEAVY if m in sys.modules)}, out)
''').replace("HEAVY", repr(HEAVY))


def imported(tmp_path: Path, code: str) -> dict:
    """Run ``code`` in a fresh interpreter; the exit code (if it exited) and the heavy
    packages it imported."""
    report = tmp_path / "report.json"
    env = {**os.environ, "MOVING_SLIDE_CACHE": str(tmp_path / "cache"), "OPENBLAS_NUM_THREADS": "1"}
    done = subprocess.run([sys.executable, "-c", PROBE, str(report), code], cwd=tmp_path,
                          capture_output=True, text=True, env=env, timeout=300)
    assert done.returncode == 0, done.stderr
    return json.loads(report.read_text())


def main_call(*argv: str) -> str:
    return f"from scenarios.cli.main import main; code = main({list(argv)!r})"


@pytest.mark.parametrize("argv", [["--help"], ["run", "--help"], ["compare", "--help"],
                                  ["synth", "--help"]])
def test_help_imports_nothing_heavy(tmp_path, argv):
    assert imported(tmp_path, main_call(*argv)) == {"code": 0, "heavy": []}


def test_synth_imports_neither_mujoco_nor_rerun(tmp_path):
    result = imported(tmp_path, main_call("synth", "--method", "h2", "--json"))
    assert result["heavy"] == ["cvxpy"]


def test_a_run_with_its_gain_cached_imports_no_cvxpy(tmp_path):
    scenario = tmp_path / "short.toml"
    scenario.write_text(SHORT)
    first = imported(tmp_path, main_call("run", str(scenario), "--controller", "h2", "--out",
                                         str(tmp_path / "first.rrd")))
    assert "cvxpy" in first["heavy"]                        # synthesised, into the cache
    again = imported(tmp_path, main_call("run", str(scenario), "--controller", "h2", "--out",
                                         str(tmp_path / "again.rrd")))
    assert again["heavy"] == ["mujoco", "pinocchio", "rerun"]


def test_a_run_without_recording_imports_no_rerun(tmp_path):
    scenario = tmp_path / "short.toml"
    scenario.write_text(SHORT)
    code = ("from scenarios.definition.settings import load_scenario\n"
            "from scenarios.running.experiment import run_one\n"
            f"outcome = run_one(load_scenario({str(scenario)!r}), 'mpc', 1, None)\n"
            "assert outcome.log.completed, outcome.log.status")
    assert imported(tmp_path, code)["heavy"] == ["mujoco", "pinocchio"]
