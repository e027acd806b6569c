"""Arguments and helpers shared by ``run`` and ``compare``."""

from __future__ import annotations

import argparse
import os
import signal
import sys
from collections.abc import Iterator
from contextlib import contextmanager
from pathlib import Path
from typing import TYPE_CHECKING

from moving_slide.errors import EXIT_DIVERGED, BadInput

if TYPE_CHECKING:
    from scenarios.definition.settings import Scenario

DEFAULT_FOLDER = Path("recordings")
# EXIT_INTERRUPTED (130) is 128 + SIGINT; SIGTERM and SIGHUP give 128 + their number
STOP_SIGNALS = (signal.SIGINT, signal.SIGTERM, signal.SIGHUP)
_received: list[int] = []


def _stop(number: int, frame: object) -> None:
    _received.append(number)
    raise KeyboardInterrupt


def install_stop_handlers() -> None:
    """SIGTERM and SIGHUP stop the program as Ctrl-C does (the run in progress ends as
    'interrupted', what was done is written); the exit code is 128 + the signal."""
    _received.clear()
    for number in STOP_SIGNALS:
        signal.signal(number, _stop)


def interrupted_exit(number: int | None = None) -> int:
    """128 + the signal that stopped the program (``number``, else the last one received)."""
    if number is None:
        number = _received[-1] if _received else signal.SIGINT
    return 128 + int(number)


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
        return interrupted_exit()
    return 0 if all(s == "completed" for s in statuses) else EXIT_DIVERGED


def say(text: str) -> None:
    """Progress and status lines go to stderr, so stdout stays clean JSON or table; a closed or
    broken stderr loses the line, never the run (and never falls back to stdout)."""
    _write(sys.stderr, text, 2)


def emit(text: str) -> None:
    """The result (table or JSON) on stdout, printed after every file is written; a closed or
    broken stdout (``| head -c 10``) loses the text, never a recording or a figure."""
    _write(sys.stdout, text, 1)


def _write(stream, text: str, fd: int) -> None:
    if stream is None:
        return
    try:
        stream.write(text + "\n")
        stream.flush()
    except (OSError, ValueError):  # broken pipe or closed descriptor: point it at /dev/null
        try:  # so the interpreter's final flush does not fail again
            devnull = os.open(os.devnull, os.O_WRONLY)
            os.dup2(devnull, fd)
            os.close(devnull)
        except OSError:
            pass
