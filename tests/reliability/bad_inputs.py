"""The table of bad inputs a user can give the CLI, and the one line each must print.

Shared by ``test_bad_input.py`` (which asserts it) and ``print_bad_inputs.py`` (which prints
``input -> line`` for the report). Each case names the fragments its line must hold: the
field, the offending value and the allowed range (or the choices).
"""

from __future__ import annotations

import contextlib
import io
import os
from dataclasses import dataclass
from pathlib import Path

from scenarios.cli.main import main
from scenarios.definition.settings import shipped_scenarios

RUN_H2 = ("run", "{toml}", "--controller", "h2", "--out", "{tmp}/out.rrd")
# the S moved so that 'line 1' passes close to a singular pose of the mechanism (in reach)
NEAR_SINGULAR = "[trajectory]\ncentre_x = -0.07\ncentre_y = -0.05\n"


@dataclass(frozen=True)
class BadInput:
    """One bad input: the argv ({toml}: a file holding ``toml``; {tmp}: a scratch folder
    holding a regular file ``file.txt``) and the fragments of the line it must print."""

    id: str
    expect: tuple[str, ...]
    toml: str = ""
    argv: tuple[str, ...] = RUN_H2
    needs: str = ""  # an optional package the check needs (the figure's matplotlib)
    folders: tuple[str, ...] = ()  # folders made in {tmp} first

    def arguments(self, tmp: Path) -> list[str]:
        toml = tmp / f"{self.id}.toml"
        return [a.format(toml=toml, tmp=tmp) for a in self.argv]

    def prepare(self, tmp: Path) -> None:
        (tmp / f"{self.id}.toml").write_bytes(self.toml.encode("utf-8", "surrogateescape"))
        (tmp / "file.txt").write_text("a regular file, not a folder\n")
        (tmp / "folder").mkdir(exist_ok=True)
        (tmp / "folder.png").mkdir(exist_ok=True)  # a figure path that is a folder
        for name in self.folders:  # folders where the case's outputs would go
            (tmp / name).mkdir(exist_ok=True)
        (tmp / "caf\udce9.toml").write_text('name = "cafe"\n')  # a Latin-1 file name
        if not (tmp / "pipe.toml").exists():
            os.mkfifo(tmp / "pipe.toml")
        if not (tmp / "loop.toml").is_symlink():
            (tmp / "loop.toml").symlink_to(tmp / "loop.toml")


CASES: tuple[BadInput, ...] = (
    # scenario name or file
    BadInput("unknown-name", ("unknown scenario 'paper-bst'", "did you mean 'paper-best'",
                              "shipped: " + ", ".join(shipped_scenarios())),
             argv=("run", "paper-bst", "--controller", "h2")),
    BadInput("missing-file", ("scenario file", "missing.toml'", "does not exist"),
             argv=("run", "{tmp}/missing.toml", "--controller", "h2")),
    BadInput("file-is-folder", ("scenario file", "folder'", "is a folder, expected a .toml file"),
             argv=("run", "{tmp}/folder", "--controller", "h2")),
    BadInput("toml-syntax", ("TOML syntax error", "line 1, column 8"), toml="[timing\nTs = 0.01\n"),
    BadInput("not-utf8", ("not-utf8.toml: not a UTF-8 text file", "byte 0: 0xff"), toml="\udcffseed = 1\n"),
    BadInput("name-with-slash", ("name: must be a non-empty string without '/'", "got '../escape'"),
             toml='name = "../escape"\n'),
    BadInput("toml-duplicate-key", ("TOML syntax error", "Cannot overwrite a value", "line 2"),
             toml="seed = 1\nseed = 2\n"),
    # unknown keys
    BadInput("unknown-key", ("disturbance.measurement.sdt: unknown key", "did you mean 'std'",
                             "allowed: kind, std, amplification, windows, every_traversal"),
             toml="[disturbance.measurement]\nsdt = 1e-4\n"),
    BadInput("unknown-table", ("timnig: unknown key", "did you mean 'timing'", "allowed: name,"),
             toml="[timnig]\nTs = 0.01\n"),
    # wrong types
    BadInput("Ts-string", ("timing.Ts", "expected a number", "got '0.01'"), toml='[timing]\nTs = "0.01"\n'),
    BadInput("horizon-float", ("controllers.mpc.horizon", "expected an integer", "got 2.5"),
             toml="[controllers.mpc]\nhorizon = 2.5\n"),
    BadInput("preview-string", ("controllers.mpc.preview", "expected true or false", "got 'yes'"),
             toml='[controllers.mpc]\npreview = "yes"\n'),
    BadInput("seed-string", ("seed", "expected an integer", "got 'one'"), toml='seed = "one"\n'),
    BadInput("seed-float", ("seed", "expected an integer", "got 1.5"), toml="seed = 1.5\n"),
    BadInput("seed-negative", ("seed", "must be an integer >= 0", "got -1"), toml="seed = -1\n"),
    BadInput("repeat-zero", ("repeat", "must be an integer >= 1", "got 0"), toml="repeat = 0\n"),
    BadInput("repeat-too-long", ("repeat = 10000000", "9e+09 control steps", "allowed <= 2e+06",
                                 "repeat <= 2222 here"), toml="repeat = 10000000\n"),
    BadInput("trajectory-too-long", ("trajectory: the run would be 1e+08 control steps",
                                     "allowed <= 2e+06", "shorten trajectory.motion"),
             toml="[trajectory]\nmotion = 1e6\n"),
    # timing
    BadInput("Ts-negative", ("timing: Ts", "must be a finite number > 0", "got -0.01"),
             toml="[timing]\nTs = -0.01\n"),
    BadInput("Ts-not-multiple", ("Ts = 0.0105", "whole multiple (>= 1) of physics_step = 0.001",
                                 "got 10.5 physics steps"), toml="[timing]\nTs = 0.0105\n"),
    BadInput("Ts-too-long", ("timing.Ts = 2.0", "must lie in (0, 0.9] s"), toml="[timing]\nTs = 2.0\n"),
    BadInput("integrator", ("timing: integrator", "must be one of implicitfast, rk4", "got 'euler'"),
             toml='[timing]\nintegrator = "euler"\n'),
    # noise
    BadInput("noise-nan", ("disturbance.measurement: std", "must be a finite number >= 0", "got nan"),
             toml="[disturbance.measurement]\nstd = nan\n"),
    BadInput("noise-negative", ("disturbance.process: std", "must be a finite number >= 0", "got -0.001"),
             toml="[disturbance.process]\nstd = -1e-3\n"),
    BadInput("amplification-below-1", ("disturbance.measurement: amplification", "must be a finite number >= 1",
                                       "got 0.5"), toml="[disturbance.measurement]\namplification = 0.5\n"),
    BadInput("window-after-run", ("disturbance.measurement.windows[0]", "[8, 12] ends after the run",
                                  "within [0, 9] s"), toml="[disturbance.measurement]\nwindows = [[8.0, 12.0]]\n"),
    BadInput("window-before-start", ("disturbance.measurement: windows[0]", "0 <= start < end", "got [-1.0, 2.0]"),
             toml="[disturbance.measurement]\nwindows = [[-1.0, 2.0]]\n"),
    BadInput("windows-overlap", ("disturbance.measurement: windows[1]",
                                 "[3, 5] overlaps the previous window ending at 4", "sorted and disjoint"),
             toml="[disturbance.measurement]\nwindows = [[2.0, 4.0], [3.0, 5.0]]\n"),
    # controllers
    BadInput("horizon-zero", ("controllers.mpc", "horizon = 0", "must be an integer >= 1"),
             toml="[controllers.mpc]\nhorizon = 0\n"),
    BadInput("Qy-wrong-shape", ("controllers.mpc", "Qy = [[1.0, 0.0], [0.0, 1.0]]",
                                "symmetric positive-definite (3, 3) matrix"),
             toml="[controllers.mpc]\nQy = [[1.0, 0.0], [0.0, 1.0]]\n"),
    BadInput("Qu-negative", ("controllers.mpc", "Qu = -0.0001", "finite scalar > 0"),
             toml="[controllers.mpc]\nQu = -1e-4\n"),
    BadInput("static-Qu-zero", ("controllers.hinf: Qu", "must be a finite number > 0", "got 0.0"),
             toml="[controllers.hinf]\nQu = 0.0\n"),
    BadInput("static-Qy-list", ("controllers.h2.Qy", "expected a number", "got [1.0, 2.0]"),
             toml="[controllers.h2]\nQy = [1.0, 2.0]\n"),
    BadInput("tuning-bounds-inverted", ("q_y_min, q_y_max = 0.2, 0.1", "0 < q_y_min < q_y_max"),
             toml="[controllers.mpc-tuned]\nq_y_min = 0.2\nq_y_max = 0.1\n"),
    BadInput("forgetting", ("forgetting = 1.5", "must lie in (0, 1)"),
             toml="[controllers.mpc-tuned]\nforgetting = 1.5\n"),
    BadInput("a-negative", ("controllers.anisotropic: a", "must be a finite number >= 0", "got -1.0"),
             toml="[controllers.anisotropic]\na = -1.0\n"),
    BadInput("a-nan", ("controllers.anisotropic: a", "must be a finite number >= 0", "got nan"),
             toml="[controllers.anisotropic]\na = nan\n"),
    BadInput("a-inf", ("controllers.hinf: a", "must be a finite number >= 0", "got inf"),
             toml="[controllers.hinf]\na = inf\n"),
    BadInput("limits-negative", ("limits: max_torque", "must be a finite number > 0", "got -1.0"),
             toml="[limits]\nmax_torque = -1.0\n"),
    # trajectory and robot
    BadInput("trajectory-out-of-reach", ("trajectory: s trajectory at t = 0.000 s (segment 'line 1')", "out of reach",
                                         "|cos(theta2)| = 3.19", "allowed < 1"),
             toml="[trajectory]\ncentre_x = 0.3\n"),
    BadInput("trajectory-near-singular", ("trajectory: s trajectory at t = 0.000 s (segment 'line 1')",
                                          "singularity margin 0.142", "allowed >= 0.2"),
             toml=NEAR_SINGULAR),
    BadInput("ramp-too-long", ("trajectory: ramp = 5.0", "must lie in (0, motion / 2 = 4.0] s"),
             toml="[trajectory]\nramp = 5.0\n"),
    BadInput("robot-unassemblable", ("robot: geometry cannot be assembled",
                                     "base-to-pin distance 0.3201 m", "(0.0000, 0.1000) m"),
             toml="[robot]\ncrank_length = 0.05\ndistal_length = 0.05\n"),
    BadInput("robot-mass-negative", ("robot: platform_mass = -1.0", "must lie in (0.0, inf)"),
             toml="[robot]\nplatform_mass = -1.0\n"),
    BadInput("baseline-unknown", ("baseline = 'nope'", "unknown scenario 'nope'", "shipped: " + ", ".join(shipped_scenarios())),
             toml='baseline = "nope"\n', argv=("compare", "{toml}", "--out", "{tmp}")),
    # command-line options
    BadInput("controller-case", ("controller 'H2' is unknown", "did you mean 'h2'",
                                 "allowed: mpc, mpc-tuned, h2, hinf, anisotropic"),
             argv=("run", "paper-identical", "--controller", "H2")),
    BadInput("controller-missing", ("the following arguments are required: --controller",),
             argv=("run", "paper-identical")),
    BadInput("seed-option-float", ("argument --seed", "invalid int value: '1.5'"),
             argv=("run", "paper-identical", "--controller", "h2", "--seed", "1.5")),
    BadInput("out-under-a-file", ("--out", "file.txt/x.rrd'", "file.txt' is a file, not a folder"),
             argv=("run", "paper-identical", "--controller", "h2", "--out", "{tmp}/file.txt/x.rrd")),
    BadInput("out-in-proc", ("--out: recording '/proc/x.rrd'", "folder is not writable"),
             argv=("run", "paper-identical", "--controller", "h2", "--out", "/proc/x.rrd")),
    BadInput("out-is-folder", ("--out", "folder'", "is a folder, expected a .rrd file path"),
             argv=("run", "paper-identical", "--controller", "h2", "--out", "{tmp}/folder")),
    BadInput("compare-out-is-file", ("--out", "file.txt'", "is a file, not a folder"),
             argv=("compare", "paper-identical", "--out", "{tmp}/file.txt")),
    BadInput("compare-out-in-proc", ("--out: recording '/proc/paper-identical-mpc-seed1.rrd'",
                                     "folder is not writable"),
             argv=("compare", "paper-identical", "--out", "/proc")),
    BadInput("figure-under-a-file", ("--figure", "file.txt/f.png'", "file.txt' is a file, not a folder"),
             argv=("compare", "paper-identical", "--out", "{tmp}", "--figure", "{tmp}/file.txt/f.png"),
             needs="matplotlib"),
    BadInput("mjcf-under-a-file", ("--mjcf: cannot write", "file.txt/m.xml", "Not a directory"),
             argv=("model", "--mjcf", "{tmp}/file.txt/m.xml")),
    # issue 14, class 1: work without bounds (a stated budget; extreme finite values)
    BadInput("horizon-3000-preview", ("the run would take about", "allowed <= 3600 s",
                                      "budget of one run is 3600 s of compute and 4 GiB"),
             toml="[controllers.mpc]\nhorizon = 3000\npreview = true\n"),
    BadInput("horizon-100000", ("controllers.mpc.horizon = 100000", "allowed <= 5461", "GiB",
                                "budget of one run"), toml="[controllers.mpc-tuned]\nhorizon = 100000\n"),
    BadInput("physics-step-1e-7", ("the run would take about", "allowed <= 3600 s", "timing.physics_step"),
             toml="[timing]\nphysics_step = 1e-7\n"),
    BadInput("physics-step-5e-324", ("timing.physics_step", "5e-324 is out of the range of a setting",
                                     "1e-12 <= |value| <= 1e+12"), toml="[timing]\nphysics_step = 5e-324\n"),
    BadInput("physics-step-tiny", ("physics_step = 1e-12", "allowed <= 8e+07", "budget of one run"),
             toml="[timing]\nphysics_step = 1e-12\n"),
    BadInput("mass-1e300", ("robot.platform_mass", "1e+300 is out of the range"),
             toml="[robot]\nplatform_mass = 1e300\n"),
    BadInput("radius-1e-300", ("trajectory.radius", "1e-300 is out of the range"),
             toml="[trajectory]\nradius = 1e-300\n"),
    BadInput("seed-beyond-int64", ("seed", "out of the range of an integer setting", "int64"),
             toml="seed = 100000000000000000000\n"),
    # class 2: inputs that cannot give a finite result
    BadInput("measurement-std-1e200", ("disturbance.measurement.std", "1e+200 is out of the range"),
             toml="[disturbance.measurement]\nstd = 1e200\n"),
    BadInput("nominal-error-std-1e200", ("controllers.mpc_tuned.nominal_error_std", "out of the range"),
             toml="[controllers.mpc-tuned]\nnominal_error_std = 1e200\n"),
    BadInput("static-Qy-1e200", ("controllers.h2.Qy", "1e+200 is out of the range"),
             toml="[controllers.h2]\nQy = 1e200\n"),
    BadInput("mpc-Qu-1e-300", ("controllers.mpc.Qu", "1e-300 is out of the range"),
             toml="[controllers.mpc]\nQu = 1e-300\n"),
    BadInput("static-weight-ratio", ("controllers.anisotropic: Qy / Qu = 1e+06 / 1e-06 = 1e+12",
                                     "must lie in [1e-08, 1e+08]"),
             toml="[controllers.anisotropic]\nQy = 1e6\nQu = 1e-6\n"),
    # class 4: names that cannot name a file
    BadInput("name-newline", ("name: must hold printable characters only", "'a\\nb'"),
             toml='name = "a\\nb"\n'),
    BadInput("name-too-long", ("name: 240 bytes, allowed <= 190", "file name holds 255 bytes"),
             toml=f'name = "{"x" * 240}"\n'),
    BadInput("out-name-too-long", ("--out", "file name of 300 bytes", "allowed <= 237"),
             argv=("run", "paper-identical", "--controller", "h2", "--out", "{tmp}/" + "x" * 296 + ".rrd")),
    # class 5: outputs checked before the first run
    BadInput("figure-is-folder", ("--figure", "folder.png'", "is a folder, expected a file path"),
             argv=("compare", "paper-identical", "--out", "{tmp}", "--figure", "{tmp}/folder.png"),
             needs="matplotlib"),
    BadInput("figure-in-proc", ("--figure: figure '/proc/f.png'", "folder '/proc' is not writable"),
             argv=("compare", "paper-identical", "--out", "{tmp}", "--figure", "/proc/f.png"),
             needs="matplotlib"),
    BadInput("recording-is-folder", ("--out", "paper-identical-hinf-seed1.rrd'",
                                     "is a folder, expected a .rrd file path"),
             argv=("compare", "paper-identical", "--out", "{tmp}"),
             folders=("paper-identical-hinf-seed1.rrd",)),
    # class 6: aliases and look-alikes
    BadInput("alias-twice", ("controllers: keys 'mpc-tuned' and 'mpc_tuned' name the same field",
                             "keep one"),
             toml="[controllers.mpc-tuned]\nQy = 0.1\n[controllers.mpc_tuned]\nQy = 0.2\n"),
    BadInput("alias-twice-in-a-field", ("timing: keys 'physics-step' and 'physics_step' name the same field",),
             toml="[timing]\nphysics-step = 0.001\nphysics_step = 0.002\n"),
    BadInput("scenario-is-fifo", ("scenario file", "pipe.toml' is a FIFO (named pipe)"),
             argv=("run", "{tmp}/pipe.toml", "--controller", "h2")),
    BadInput("scenario-is-device", ("scenario file '/dev/null' is a character device",),
             argv=("run", "/dev/null", "--controller", "h2")),
    BadInput("scenario-symlink-loop", ("scenario file", "loop.toml' is a symlink loop"),
             argv=("run", "{tmp}/loop.toml", "--controller", "h2")),
    BadInput("scenario-name-not-utf8", ("scenario file", "caf\\udce9.toml'", "not a UTF-8 file name"),
             argv=("run", "{tmp}/caf\udce9.toml", "--controller", "h2")),
    BadInput("out-name-not-utf8", ("--out", "not a UTF-8 file name"),
             argv=("run", "paper-identical", "--controller", "h2", "--out", "{tmp}/x\udcff.rrd")),
    BadInput("toml-nested-deeply", ("values nested too deeply",), toml="x = " + "[" * 5000 + "]" * 5000 + "\n"),
    BadInput("synth-a-nan", ("a: mean anisotropy level", "finite and >= 0", "got nan"),
             argv=("synth", "--a", "nan")),
    BadInput("synth-a-inf", ("a: mean anisotropy level", "finite and >= 0", "got inf"),
             argv=("synth", "--a", "inf")),
    BadInput("synth-a-negative", ("a: mean anisotropy level", "finite and >= 0", "got -1.0"),
             argv=("synth", "--a", "-1")),
    BadInput("synth-a-text", ("argument --a", "invalid float value: 'abc'"), argv=("synth", "--a", "abc")),
    BadInput("synth-sweep-negative", ("a: mean anisotropy level", "finite and >= 0", "got -2.0"),
             argv=("synth", "--sweep-a", "0.1,-2")),
    BadInput("synth-Qu-zero", ("Qu = 0.0", "must be a finite scalar > 0"), argv=("synth", "--qu", "0")),
    BadInput("synth-Qy-nan", ("Qy = nan", "must be a finite scalar > 0"), argv=("synth", "--qy", "nan")),
    BadInput("synth-method", ("argument --method", "invalid choice: 'lqr'", "'h2', 'hinf', 'anisotropic'"),
             argv=("synth", "--method", "lqr")),
    BadInput("unknown-command", ("argument COMMAND", "invalid choice: 'simulate'", "'model', 'synth'"),
             argv=("simulate",)),
)


def run_case(case: BadInput, tmp: Path) -> tuple[int, str]:
    """(exit code, stderr) of the CLI run in-process on ``case``; argparse's exit is caught."""
    case.prepare(tmp)
    err = io.StringIO()
    with contextlib.redirect_stderr(err), contextlib.redirect_stdout(io.StringIO()):
        try:
            code = main(case.arguments(tmp))
        except SystemExit as stop:
            code = int(stop.code or 0)
    return code, err.getvalue()
