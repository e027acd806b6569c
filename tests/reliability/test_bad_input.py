"""Bad input as a user gives it: every case of ``bad_inputs.CASES`` exits non-zero with one
line on stderr naming the field, the value and the allowed range, and no traceback; the
Python API raises a specific exception type with the same kind of message."""

from __future__ import annotations

import math
import os
import subprocess
import sys
from collections.abc import Callable
from dataclasses import dataclass
from pathlib import Path

import numpy as np
import pytest
import rerun as rr
from bad_inputs import CASES, NEAR_SINGULAR, BadInput, run_case

from controllers import MPCSettings, TunedMPCSettings
from controllers.sections import StaticEntry
from robot import SlideParameters
from scenarios.cli.main import main
from scenarios.definition.disturbances import WhiteStream
from scenarios.definition.settings import Scenario, TimingSettings, load_scenario
from scenarios.definition.tables import from_table
from scenarios.definition.trajectory import STrajectory
from scenarios.running.experiment import run_one
from synthesis.plant import paper_plant
from synthesis.statefbk import design

CONSOLE = Path(sys.executable).with_name("moving-slide")


def test_the_table_is_large_and_unique() -> None:
    assert len(CASES) >= 30
    assert len({case.id for case in CASES}) == len(CASES)


@pytest.mark.parametrize("case", CASES, ids=[case.id for case in CASES])
def test_cli_prints_one_line_naming_field_value_and_range(case: BadInput, tmp_path: Path) -> None:
    if case.needs:
        pytest.importorskip(case.needs)
    code, err = run_case(case, tmp_path)
    lines = err.strip().splitlines()
    assert code == 2, err
    assert len(lines) == 1, err
    assert lines[0].startswith("moving-slide"), err
    assert "Traceback" not in err
    for fragment in case.expect:
        assert fragment in lines[0], (fragment, lines[0])
    assert not [p for p in tmp_path.glob("*.rrd") if p.is_file()], "no recording may be written for bad input"


def test_console_script_in_real_processes(tmp_path: Path) -> None:
    """The installed script, three bad inputs at once: exit 2, one line, no traceback."""
    broken = tmp_path / "broken.toml"
    broken.write_text("[disturbance.measurement]\nstd = nan\n")
    near = tmp_path / "near.toml"
    near.write_text(NEAR_SINGULAR)
    argvs = {
        "synth-a-nan": ["synth", "--a", "nan"],
        "toml-nan": ["run", str(broken), "--controller", "mpc"],
        "near-singular": ["compare", str(near), "--out", str(tmp_path)],
    }
    env = {**os.environ, "MOVING_SLIDE_CACHE": "off"}
    running = {key: subprocess.Popen([str(CONSOLE), *argv], stdout=subprocess.PIPE, stderr=subprocess.PIPE,
                                     text=True, cwd=tmp_path, env=env, stdin=subprocess.DEVNULL)
               for key, argv in argvs.items()}
    errors = {key: process.communicate(timeout=120) for key, process in running.items()}
    for key, process in running.items():
        assert process.returncode == 2, (key, errors[key])
    lines = {key: err.strip().splitlines() for key, (_, err) in errors.items()}
    assert lines["synth-a-nan"] == [
        "moving-slide: error: a: mean anisotropy level must be finite and >= 0, got nan"]
    assert lines["toml-nan"] == [
        f"moving-slide: error: {broken}: disturbance.measurement: std: must be a finite number >= 0, got nan"]
    assert lines["near-singular"] == [
        f"moving-slide: error: {near}: trajectory: s trajectory at t = 0.000 s (segment 'line 1'), "
        "pose (x, y, psi) = (-0.0480 m, -0.1229 m, 0.0000 rad): singularity margin 0.142, allowed >= 0.2"]
    assert all(out == "" for out, _ in errors.values())


def _paper() -> Scenario:
    return load_scenario("paper-identical")


@dataclass(frozen=True)
class _Unchecked:
    """Settings without range checks: the table reader itself must refuse nan / inf."""

    x: float = 0.0
    pair: tuple[float, float] = (0.0, 1.0)


API_CASES: list[tuple[str, Callable[[Path], object], type[Exception], tuple[str, ...]]] = [
    ("load-unknown", lambda tmp: load_scenario("paper-identicl"), ValueError,
     ("unknown scenario 'paper-identicl'", "did you mean 'paper-identical'")),
    ("timing-not-multiple", lambda tmp: TimingSettings(Ts=0.0025, physics_step=0.001), ValueError,
     ("Ts = 0.0025", "whole multiple", "2.5 physics steps")),
    ("noise-nan-direct", lambda tmp: WhiteStream(std=math.nan), ValueError,
     ("std", "finite number >= 0", "got nan")),
    ("noise-window-inverted", lambda tmp: WhiteStream(windows=((3.0, 2.0),)), ValueError,
     ("windows[0]", "0 <= start < end", "[3.0, 2.0]")),
    ("static-a-inf", lambda tmp: StaticEntry(a=math.inf), ValueError, ("a:", "finite number >= 0", "inf")),
    ("tuned-bounds", lambda tmp: TunedMPCSettings(q_y_min=0.2, q_y_max=0.1), ValueError,
     ("q_y_min, q_y_max = 0.2, 0.1", "0 < q_y_min < q_y_max")),
    ("mpc-horizon", lambda tmp: MPCSettings(horizon=0), ValueError, ("horizon = 0", "integer >= 1")),
    ("mpc-Qu-shape", lambda tmp: MPCSettings(Qu=np.eye(3)), ValueError, ("Qu", "(4, 4) matrix")),
    ("robot-unassemblable", lambda tmp: SlideParameters(crank_length=0.05, distal_length=0.05),
     ValueError, ("cannot be assembled", "0.3201 m", "(0.0000, 0.1000) m")),
    ("trajectory-near-singular", lambda tmp: Scenario(name="x", trajectory=STrajectory(centre_x=-0.07, centre_y=-0.05)),
     ValueError, ("trajectory: ", "segment 'line 1'", "singularity margin 0.142", "allowed >= 0.2")),
    ("scenario-seed", lambda tmp: Scenario(name="x", seed=-2), ValueError, ("seed", ">= 0", "-2")),
    ("plant-weight", lambda tmp: paper_plant(qy=-1.0), ValueError, ("Qy", "> 0", "-1.0")),
    ("design-a-nan", lambda tmp: design(paper_plant(), "anisotropic", math.nan), ValueError,
     ("a:", "finite and >= 0", "nan")),
    ("design-method", lambda tmp: design(paper_plant(), "lqr", 0.25), ValueError,
     ("method", "h2, hinf, anisotropic", "'lqr'")),
    ("run-controller", lambda tmp: run_one(_paper(), "lqr", 0, None), ValueError,
     ("controller 'lqr' is unknown", "allowed: mpc")),
    ("run-out-under-file", lambda tmp: run_one(_paper(), "h2", 0, tmp / "file.txt" / "x.rrd"), ValueError,
     ("file.txt' is a file, not a folder",)),
    ("table-nan-net", lambda tmp: from_table(_Unchecked, {"x": math.nan}, "loose"), ValueError,
     ("loose.x: must be finite, got nan",)),
    ("table-inf-in-tuple", lambda tmp: from_table(_Unchecked, {"pair": [0.0, math.inf]}, "loose"),
     ValueError, ("loose.pair: must be finite, got [0.0, inf]",)),
    ("run-out-in-proc", lambda tmp: run_one(_paper(), "h2", 0, Path("/proc/x.rrd")), ValueError,
     ("'/proc/x.rrd'", "not writable")),
]


@pytest.mark.parametrize(("call", "kind", "fragments"), [c[1:] for c in API_CASES],
                         ids=[c[0] for c in API_CASES])
def test_api_raises_a_specific_error(call: Callable[[Path], object], kind: type[Exception],
                                     fragments: tuple[str, ...], tmp_path: Path) -> None:
    (tmp_path / "file.txt").write_text("x")
    with pytest.raises(kind) as raised:
        call(tmp_path)
    for fragment in fragments:
        assert fragment in str(raised.value), (fragment, str(raised.value))


def test_disk_full_is_one_line_and_leaves_no_truncated_file(tmp_path: Path, monkeypatch: pytest.MonkeyPatch,
                                                         capsys: pytest.CaptureFixture[str]) -> None:
    """Rerun's file writer failing (as on a full disk) is exit 1 with one line, and neither the
    target nor a partial file is left."""
    def full_disk(self: rr.RecordingStream, *args: object, **kwargs: object) -> None:
        raise RuntimeError("File-writer thread shut down prematurely")
    monkeypatch.setattr(rr.RecordingStream, "flush", full_disk)
    out = tmp_path / "h2.rrd"
    assert main(["run", "paper-identical", "--controller", "h2", "--out", str(out)]) == 1
    (line,) = capsys.readouterr().err.strip().splitlines()
    assert line.startswith(f"moving-slide: error: cannot write the recording {out}: File-writer thread "
                           f"shut down prematurely (") and line.endswith(f"bytes free in {tmp_path})")
    assert list(tmp_path.iterdir()) == []
