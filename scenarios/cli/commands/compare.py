"""``moving-slide compare SCENARIO``: all five controllers on the same noise, the paper's
claims checked, every run recorded."""

from __future__ import annotations

import argparse
from pathlib import Path
from typing import TYPE_CHECKING

from controllers.registry import CONTROLLERS
from moving_slide.errors import BadInput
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

if TYPE_CHECKING:
    from scenarios.evaluation.outcome import RunOutcome


def register(subparsers: argparse._SubParsersAction) -> None:
    parser = subparsers.add_parser(
        "compare", help="run every controller on a scenario and check the paper's claims",
        description=f"Run {', '.join(CONTROLLERS)} on the same scenario and noise; print "
                    "metrics and the paper's claims; write one .rrd per run.")
    add_scenario_arguments(parser)
    parser.add_argument("--controllers", type=str, default=None, metavar="A,B,...",
                        help=f"a subset, comma-separated (default: all of {','.join(CONTROLLERS)})")
    parser.add_argument("--out", type=Path, default=None, metavar="DIR",
                        help=f"folder for the recordings, created if missing (default: {DEFAULT_FOLDER})")
    parser.add_argument("--figure", type=Path, default=None, metavar="FILE.png",
                        help="also draw a Fig.-3-style figure (needs matplotlib: pip install "
                             "'moving-slide[figure]')")
    parser.add_argument("--no-twin", action="store_true",
                        help="skip the noise-free twins (no error split, faster)")
    parser.add_argument("--linear-samples", type=int, default=200_000, metavar="N",
                        help="samples of the linear-plant attenuation claims (default 2e5)")
    parser.set_defaults(handler=handle)


class _Progress:
    """A line on stderr after each run (``[##...] 2/5 mpc-tuned: completed (0.34 s)``) and,
    on a terminal, the percentage of the run under way (:class:`Progress`); each outcome is
    kept in ``finished`` too."""

    def __init__(self, total: int, finished: dict[str, RunOutcome]) -> None:
        self.total, self.done, self.current, self.finished = total, 0, None, finished

    def steps(self, name: str) -> Progress:
        self.current = Progress(name)
        return self.current

    def __call__(self, name: str, outcome: RunOutcome) -> None:
        if self.current is not None:
            self.current.finish()
        self.finished[name] = outcome
        self.done += 1
        bar = "#" * self.done + "." * (self.total - self.done)
        say(f"[{bar}] {self.done}/{self.total} {name}: {outcome.log.status} "
            f"({outcome.metrics.wall_s:.2f} s)")


def controller_subset(text: str | None) -> tuple[str, ...]:
    """The controllers of ``--controllers a,b`` in the order given (all without it)."""
    from scenarios.simulation.build import check_controller_name
    if text is None:
        return tuple(CONTROLLERS)
    names = [part.strip() for part in text.split(",") if part.strip()]
    if not names:
        raise BadInput(f"--controllers: give one or more of {','.join(CONTROLLERS)}, got {text!r}")
    with naming("--controllers"):
        for name in names:
            check_controller_name(name)
    return tuple(dict.fromkeys(names))


def output_folder(folder: Path | None) -> Path:
    """The recordings' folder, created (with its parents) if missing, as ``run`` does."""
    folder = DEFAULT_FOLDER if folder is None else folder
    if folder.exists() and not folder.is_dir():
        raise BadInput(f"--out {str(folder)!r}: is a file, not a folder")
    try:
        folder.mkdir(parents=True, exist_ok=True)
    except OSError as error:
        raise BadInput(f"--out {str(folder)!r}: cannot create the folder ({error.strerror})") from None
    return folder


def handle(args: argparse.Namespace) -> int:
    # here, not at import: the runs need MuJoCo, Pinocchio and Rerun, --help none of them
    from scenarios.definition.settings import load_scenario
    from scenarios.evaluation.claims import evaluate
    from scenarios.output.report import NULL_REASONS, claims_text, comparison_json, table
    from scenarios.output.strict_json import dumps
    from scenarios.running.experiment import check_recordings, compare, recording_path
    scenario, seed = scenario_and_seed(args)
    controllers = controller_subset(args.controllers)
    try:
        baseline = load_scenario(scenario.baseline) if scenario.baseline else None
    except BadInput as error:
        raise BadInput(f"{args.scenario}: baseline = {scenario.baseline!r}: {error}") from None
    folder = output_folder(args.out)
    # every output is checked before the first run: the recordings (unique names, none a
    # folder, room on the disk) and the figure
    tag = "baseline" if baseline is not None and baseline.name == scenario.name else ""
    planned = [recording_path(folder, scenario, name, seed) for name in controllers]
    if baseline is not None:
        planned += [recording_path(folder, baseline, name, seed, tag) for name in controllers]
    steps = max(round(s.duration / s.timing.Ts) for s in (scenario, baseline) if s is not None)
    with naming("--out"):
        check_recordings(planned, steps)
    if args.figure is not None:
        from scenarios.output.figure import check_figure_path
        with naming("--figure"):
            check_figure_path(args.figure)

    if args.linear_samples < 1000:
        raise BadInput(f"--linear-samples: must be an integer >= 1000, got {args.linear_samples}")
    twin = not args.no_twin
    outcomes: dict[str, RunOutcome] = {}
    base_outcomes: dict[str, RunOutcome] = {}
    try:
        progress = _Progress(len(controllers), outcomes)
        compare(scenario, seed, folder, controllers, progress, twin=twin, steps=progress.steps)
        statuses = [o.log.status for o in outcomes.values()]
        if baseline is not None and "interrupted" not in statuses:
            say(f"baseline {baseline.name} for the 'best settings' claim:")
            progress = _Progress(len(controllers), base_outcomes)
            compare(baseline, seed, folder, controllers, progress, tag, twin=twin, steps=progress.steps)
    except BaseException:  # the runs that finished still print their metrics
        if outcomes:
            emit(dumps(comparison_json(scenario, seed, outcomes, []), NULL_REASONS) if args.json
                 else table(outcomes))
        raise
    base = base_outcomes or None
    statuses = [o.log.status for o in (*outcomes.values(), *base_outcomes.values())]
    claims = evaluate({n: o.metrics for n, o in outcomes.items()},
                      {n: o.log for n, o in outcomes.items()},
                      None if base is None else {n: o.metrics for n, o in base.items()},
                      baseline.name if baseline is not None else "", scenario, args.linear_samples)
    if args.figure is not None and outcomes:  # files first: a closed stdout costs none of them
        from scenarios.output.figure import draw_comparison
        draw_comparison(args.figure, scenario, {n: o.log for n, o in outcomes.items()}, seed)
        say(f"figure: {args.figure}")
    if args.json:
        emit(dumps(comparison_json(scenario, seed, outcomes, claims), NULL_REASONS))
    else:
        emit(f"{scenario.name} (seed {seed}): {scenario.description}\n{table(outcomes)}\n\n"
             f"{claims_text(claims)}")
    say(f"recordings in {folder}/")
    return status_exit(statuses)
