"""Arguments and helpers shared by ``run`` and ``compare``."""

from __future__ import annotations

import argparse
import sys
from collections.abc import Iterator
from contextlib import contextmanager
from pathlib import Path
from typing import TYPE_CHECKING

from moving_slide.errors import EXIT_DIVERGED, EXIT_INTERRUPTED, BadInput

if TYPE_CHECKING:
    from scenarios.definition.settings import Scenario

DEFAULT_FOLDER = Path("recordings")


def add_scenario_arguments(parser: argparse.ArgumentParser) -> None:
    parser.add_argument("scenario", metavar="SCENARIO",
                        help="a shipped scenario name (paper-identical, paper-best, payload-heavy, payload-light, "
                             "saturated) or a .toml path")
    parser.add_argument("--seed", type=int, default=None,
                        help="noise seed (an integer; default: the scenario's seed)")
    parser.add_argument("--json", action="store_true", help="print JSON instead of a table")


def scenario_and_seed(args: argparse.Namespace) -> tuple[Scenario, int]:
    from scenarios.definition.settings import load_scenario  # here: --help needs no numpy
    scenario = load_scenario(args.scenario)
    seed = scenario.seed if args.seed is None else args.seed
    if seed < 0:
        raise BadInput(f"--seed: must be an integer >= 0, got {seed}")
    return scenario, seed


@contextmanager
def naming(flag: str) -> Iterator[None]:
    """Bad input the library finds in the value of ``flag``: reported with the flag's name
    (library messages name what the value is, never the CLI's flags)."""
    try:
        yield
    except BadInput as error:
        raise type(error)(f"{flag}: {error}") from None


def status_exit(statuses: list[str]) -> int:
    """0 if every run completed, EXIT_INTERRUPTED after Ctrl-C, EXIT_DIVERGED otherwise."""
    if any(s == "interrupted" for s in statuses):
        return EXIT_INTERRUPTED
    return 0 if all(s == "completed" for s in statuses) else EXIT_DIVERGED


def say(text: str) -> None:
    """Progress and status lines go to stderr, so stdout stays clean JSON or table."""
    print(text, file=sys.stderr, flush=True)
