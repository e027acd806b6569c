"""The ``moving-slide`` command line: one subcommand module per job.

Each module in :mod:`scenarios.cli.commands` exposes ``register(subparsers)``, which adds its
subparser and sets ``handler`` to a function ``(args) -> int``. The errors of
:mod:`moving_slide.errors` are printed here as one line, without a traceback, and exit with
their code: 2 bad input, 3 a state no model can take (a run that diverges returns 3 too),
4 a synthesis without a verified gain; an ``OSError`` or a package of this project
shadowed by another distribution's (``moving_slide.installation``) exits 1; a Ctrl-C,
SIGTERM or SIGHUP is one line and exit code 128 + the signal (one handler,
``commands.common.install_stop_handlers``). Any other exception is a bug and stays a
traceback. Nothing but the result goes to stdout; a closed stderr or stdout costs no file.
"""

from __future__ import annotations

import argparse
import signal
import sys
import threading
from collections.abc import Sequence
from typing import NoReturn

from moving_slide.errors import EXIT_BAD_INPUT, MovingSlideError
from moving_slide.installation import check_packages


class _Parser(argparse.ArgumentParser):
    """argparse, but a usage error is one line naming the argument (and exit code 2)."""

    def error(self, message: str) -> NoReturn:
        self.exit(EXIT_BAD_INPUT, f"{self.prog}: error: {message} (see {self.prog} --help)\n")


def build_parser() -> argparse.ArgumentParser:
    from scenarios.cli import commands  # here, not at import: numpy, MuJoCo, Rerun take ~1.5 s

    parser = _Parser(
        prog="moving-slide",
        description="Predictive and anisotropic control of the Moving Slide robot.",
    )
    subparsers = parser.add_subparsers(dest="command", required=True, metavar="COMMAND")
    for module in commands.ALL:
        module.register(subparsers)
    return parser


def _one_line(text: str) -> str:
    """An error is one line, whatever a message quotes (a key holding a newline)."""
    return text.replace("\r", "\\r").replace("\n", "\\n")


def main(argv: Sequence[str] | None = None) -> int:
    from scenarios.cli.commands.common import install_stop_handlers, interrupted_exit, say

    in_main_thread = threading.current_thread() is threading.main_thread()
    if in_main_thread:
        install_stop_handlers()
    try:
        check_packages()   # before anything imports robot, controllers or synthesis
        args = build_parser().parse_args(argv)
        return int(args.handler(args))
    except MovingSlideError as error:
        say(_one_line(f"moving-slide: error: {error}"))
        return error.exit_code
    except OSError as error:  # the machine failed us (disk full): not bad input
        say(_one_line(f"moving-slide: error: {error}"))
        return 1
    except KeyboardInterrupt as stop:  # a signal outside a run's stepping loop (loading, synthesis)
        say("moving-slide: interrupted; every recording written so far is complete")
        return interrupted_exit(getattr(stop, "signal", None))
    finally:
        if in_main_thread:
            for number in (signal.SIGINT, signal.SIGTERM, signal.SIGHUP):
                signal.signal(number, signal.default_int_handler if number == signal.SIGINT
                              else signal.SIG_DFL)


if __name__ == "__main__":
    sys.exit(main())
