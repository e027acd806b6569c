"""The ``moving-slide`` command line: one subcommand module per job.

Each module in :mod:`scenarios.cli.commands` exposes ``register(subparsers)``, which adds its
subparser and sets ``handler`` to a function ``(args) -> int``. The errors of
:mod:`moving_slide.errors` are printed here as one line, without a traceback, and exit with
their code: 2 bad input, 3 a state no model can take (a run that diverges returns 3 too),
4 a synthesis without a verified gain; an ``OSError`` or a package of this project
shadowed by another distribution's (``moving_slide.installation``) exits 1, Ctrl-C 130. Any
other exception is a bug and stays a traceback.
"""

from __future__ import annotations

import argparse
import sys
from collections.abc import Sequence
from typing import NoReturn

from moving_slide.errors import EXIT_BAD_INPUT, EXIT_INTERRUPTED, MovingSlideError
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


def main(argv: Sequence[str] | None = None) -> int:
    try:
        check_packages()   # before anything imports robot, controllers or synthesis
        args = build_parser().parse_args(argv)
        return int(args.handler(args))
    except MovingSlideError as error:
        print(f"moving-slide: error: {error}", file=sys.stderr)
        return error.exit_code
    except OSError as error:  # the machine failed us (disk full): not bad input
        print(f"moving-slide: error: {error}", file=sys.stderr)
        return 1
    except KeyboardInterrupt:  # Ctrl-C outside a run's stepping loop (loading, synthesis)
        print("moving-slide: interrupted; every recording written so far is complete",
              file=sys.stderr)
        return EXIT_INTERRUPTED


if __name__ == "__main__":
    sys.exit(main())
