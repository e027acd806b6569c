"""``moving-slide run SCENARIO --controller NAME``: one closed-loop run, recorded to Rerun."""

from __future__ import annotations

import argparse
from pathlib import Path

from controllers.registry import CONTROLLERS
from scenarios.cli.commands.common import (
    DEFAULT_FOLDER,
    add_scenario_arguments,
    emit,
    naming,
    say,
    scenario_and_seed,
    status_exit,
)
from scenarios.cli.progress import Progress


def register(subparsers: argparse._SubParsersAction) -> None:
    parser = subparsers.add_parser("run", help="run one controller on a scenario against MuJoCo",
                                   description="Run one controller on a scenario; write a .rrd.")
    add_scenario_arguments(parser)
    parser.add_argument("--controller", required=True, metavar="NAME",
                        help=f"one of: {', '.join(CONTROLLERS)}")
    parser.add_argument("--out", type=Path, default=None, metavar="FILE.rrd",
                        help=f"recording (default: {DEFAULT_FOLDER}/SCENARIO-NAME-seedN.rrd)")
    parser.add_argument("--no-twin", action="store_true",
                        help="skip the noise-free twin (no error split, faster)")
    parser.set_defaults(handler=handle)


def handle(args: argparse.Namespace) -> int:
    # here, not at import: the run needs MuJoCo, Pinocchio and Rerun, --help none of them
    from scenarios.output.report import NULL_REASONS, run_json, table
    from scenarios.output.strict_json import dumps
    from scenarios.running.experiment import check_recordings, recording_path, run_one
    from scenarios.simulation.build import check_controller_name
    name = check_controller_name(args.controller)
    scenario, seed = scenario_and_seed(args)
    out = args.out
    if out is None:
        DEFAULT_FOLDER.mkdir(exist_ok=True)
        out = recording_path(DEFAULT_FOLDER, scenario, name, seed)
    with naming("--out"):
        check_recordings([out], round(scenario.duration / scenario.timing.Ts))
    progress = Progress(name)
    try:
        outcome = run_one(scenario, name, seed, out, twin=not args.no_twin, progress=progress)
    finally:
        progress.finish()
    if args.json:
        emit(dumps(run_json(scenario, seed, outcome), NULL_REASONS))
    else:
        emit(table({name: outcome}))
    say(f"{name}: {outcome.log.status}; recording {outcome.recording}")
    return status_exit([outcome.log.status])
