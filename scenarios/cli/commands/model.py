"""``moving-slide model``: our averaged model along the S next to the paper's eqs. (39)-(40),
or the MJCF of the robot a scenario simulates (with its ``[plant]`` differences, drive limits
and integrator) for the MuJoCo viewer."""

from __future__ import annotations

import argparse
import dataclasses
import json
import sys
from pathlib import Path
from typing import TYPE_CHECKING

import numpy as np

from moving_slide.errors import BadInput
from synthesis.plant import PAPER_A, PAPER_B

if TYPE_CHECKING:
    from robot.slide import MovingSlide
    from scenarios.definition.trajectory import STrajectory

PAPER_TS = 0.01                       # sampling period of eqs. (39)-(40)
COUPLING = ((2, 3), (2, 4), (5, 3), (5, 4))   # psi-row velocity couplings of A


def register(subparsers: argparse._SubParsersAction) -> None:
    parser = subparsers.add_parser(
        "model", help="averaged robot model vs the paper, or the MJCF",
        description="Averages the discrete model (eq. 37) of the scenario's nominal robot along "
                    "its S trajectory and compares it with the paper's A, B (eqs. 39-40, B[4,1] "
                    "fixed per ERRATA 1); or writes the MJCF of the robot the scenario simulates.")
    parser.add_argument("--scenario", default=None, metavar="SCENARIO",
                        help="a shipped scenario name or a .toml path (default: the built-in defaults)")
    parser.add_argument("--seed", type=int, default=None,
                        help="the seed whose randomised robot --mjcf writes (default: the scenario's)")
    parser.add_argument("--json", action="store_true", help="print JSON instead of a table")
    parser.add_argument("--mjcf", type=Path, metavar="FILE",
                        help="write the MJCF of the simulated robot to FILE (open with: "
                             "python -m mujoco.viewer --mjcf FILE)")
    parser.set_defaults(handler=run)


def run(args: argparse.Namespace) -> int:
    from robot.slide import MovingSlide  # here, not at import: Pinocchio
    from scenarios.definition.settings import Scenario, load_scenario
    from scenarios.simulation.robot import simulated_mjcf
    scenario = Scenario(name="default") if args.scenario is None else load_scenario(args.scenario)
    seed = scenario.seed if args.seed is None else args.seed
    if seed < 0:
        raise BadInput(f"--seed: must be an integer >= 0, got {seed}")
    slide = MovingSlide(scenario.robot.parameters)
    if args.mjcf is not None:
        try:
            args.mjcf.write_text(simulated_mjcf(scenario, seed))
        except OSError as error:
            raise BadInput(f"--mjcf: cannot write {args.mjcf}: {error.strerror}") from None
        print(f"wrote {args.mjcf} (python -m mujoco.viewer --mjcf {args.mjcf})", file=sys.stderr)
        if not args.json:
            return 0
    report = compare_with_paper(slide, scenario.trajectory)
    print(json.dumps(report, indent=2) if args.json else table(report))
    return 0


def compare_with_paper(slide: MovingSlide, trajectory: STrajectory) -> dict:
    """Averaged A, B along the S at the paper's Ts, the paper's matrices and their differences."""
    from robot.averaged import averaged_model
    ref = trajectory.sample(PAPER_TS)
    a, b = averaged_model(slide, ref.y, ref.yd, PAPER_TS)
    return {
        "Ts": PAPER_TS,
        "A": a.tolist(),
        "B": b.tolist(),
        "paper_A": PAPER_A.tolist(),
        "paper_B": PAPER_B.tolist(),
        "B_velocity_rows_relative_error": (b[3:] / PAPER_B[3:] - 1).tolist(),
        "A_coupling_ratio": {f"A[{i},{j}]": a[i, j] / PAPER_A[i, j] for i, j in COUPLING},
        "samples": int(ref.t.size),
        "min_singularity_margin": float(np.min(slide.singularity_margin(ref.y))),
        "parameters": dataclasses.asdict(slide.params),
        "trajectory": dataclasses.asdict(trajectory),
    }


def table(report: dict) -> str:
    """Readable side-by-side table of our averaged A, B and the paper's."""
    def side_by_side(name: str, ours: list, paper: list) -> list[str]:
        width = 12 * len(ours[0])
        lines = [f"{name + ' (ours)':<{width}}   {name + ' (paper)':<{width}}"]
        for mine, theirs in zip(ours, paper):
            lines.append("".join(f"{v:12.4e}" for v in mine) + "   " + "".join(f"{v:12.4e}" for v in theirs))
        return lines

    rel = np.array(report["B_velocity_rows_relative_error"]) * 100
    lines = [f"Averaged model along the S (Ts = {report['Ts']} s, {report['samples']} samples) "
             f"vs eqs. (39)-(40), B[4,1] = -0.010626 (ERRATA 1)", ""]
    lines += side_by_side("A", report["A"], report["paper_A"]) + [""]
    lines += side_by_side("B", report["B"], report["paper_B"]) + [""]
    lines.append("B velocity rows, ours / paper - 1 [%]:")
    lines += ["".join(f"{v:9.2f}" for v in row) for row in rel]
    lines.append(f"max |error| = {np.abs(rel).max():.2f} %")
    lines.append("A psi-row couplings, ours / paper: " + "  ".join(
        f"{key} {ratio:.2f}" for key, ratio in report["A_coupling_ratio"].items()))
    lines.append(f"smallest singularity margin along the S: {report['min_singularity_margin']:.3f}")
    return "\n".join(lines)
