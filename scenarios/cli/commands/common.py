"""Arguments and helpers shared by ``run`` and ``compare``."""

from __future__ import annotations

import argparse
import sys
from pathlib import Path

from scenarios.definition.settings import Scenario, load_scenario

DEFAULT_FOLDER = Path("recordings")
EXIT_DIVERGED = 3
EXIT_INTERRUPTED = 130


def add_scenario_arguments(parser: argparse.ArgumentParser) -> None:
    parser.add_argument("scenario", metavar="SCENARIO",
                        help="a shipped scenario name (paper-identical, paper-best, payload-heavy, payload-light, "
                             "saturated) or a .toml path")
    parser.add_argument("--seed", type=int, default=None,
                        help="noise seed (an integer; default: the scenario's seed)")
    parser.add_argument("--json", action="store_true", help="print JSON instead of a table")


def scenario_and_seed(args: argparse.Namespace) -> tuple[Scenario, int]:
    scenario = load_scenario(args.scenario)
    seed = scenario.seed if args.seed is None else args.seed
    if seed < 0:
        raise ValueError(f"--seed: must be an integer >= 0, got {seed}")
    return scenario, seed


def status_exit(statuses: list[str]) -> int:
    """0 if every run completed, EXIT_INTERRUPTED after Ctrl-C, EXIT_DIVERGED otherwise."""
    if any(s == "interrupted" for s in statuses):
        return EXIT_INTERRUPTED
    return 0 if all(s == "completed" for s in statuses) else EXIT_DIVERGED


def say(text: str) -> None:
    """Progress and status lines go to stderr, so stdout stays clean JSON or table."""
    print(text, file=sys.stderr, flush=True)
