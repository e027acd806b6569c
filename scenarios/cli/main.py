"""The ``moving-slide`` command line: one subcommand module per job.

Each module in :mod:`scenarios.cli.commands` exposes ``register(subparsers)``, which adds its
subparser and sets ``handler`` to a function ``(args) -> int``. Bad input raises
``ValueError`` with a message naming the field and the allowed range; it is printed here as
one line, without a traceback; a Ctrl-C is one line and exit code 130.
"""

from __future__ import annotations

import argparse
import sys
from collections.abc import Sequence
from typing import NoReturn


class _Parser(argparse.ArgumentParser):
    """argparse, but a usage error is one line naming the argument (and exit code 2)."""

    def error(self, message: str) -> NoReturn:
        self.exit(2, f"{self.prog}: error: {message} (see {self.prog} --help)\n")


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
        args = build_parser().parse_args(argv)
        return int(args.handler(args))
    except ValueError as error:
        print(f"moving-slide: error: {error}", file=sys.stderr)
        return 2
    except OSError as error:  # the machine failed us (disk full): not bad input
        print(f"moving-slide: error: {error}", file=sys.stderr)
        return 1
    except KeyboardInterrupt:  # Ctrl-C outside a run's stepping loop (loading, synthesis)
        print("moving-slide: interrupted; every recording written so far is complete",
              file=sys.stderr)
        return 130


if __name__ == "__main__":
    sys.exit(main())
