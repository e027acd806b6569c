"""Progress of long jobs on stderr, only when stderr is a terminal (never on stdout, never in
a pipe or a log file): a percentage at least every ``PERIOD`` seconds, or the time elapsed
for a job whose length is unknown.

Examples
--------
A terminal (``isatty``) and a clock that says 2.5 s have passed, then 3 s: one line, at the
first call only (the second comes within ``PERIOD`` of it).

>>> import io
>>> class Terminal(io.StringIO):
...     def isatty(self):
...         return True
>>> ticks = iter([0.0, 2.5, 3.0])
>>> report = Progress("mpc", stream=Terminal(), clock=lambda: next(ticks))
>>> report(50, 200)
>>> report(60, 200)
>>> report.stream.getvalue().strip()
'mpc:  25.0 %'
"""

from __future__ import annotations

import sys
import threading
import time
from collections.abc import Callable, Iterator
from contextlib import contextmanager
from typing import TextIO

PERIOD = 2.0  # seconds between two progress lines


class Progress:
    """``progress(done, total)``: writes ``label: 42 %`` to ``stream`` (default stderr) when
    ``PERIOD`` s have passed since the start or the previous line; nothing unless the stream
    is a terminal."""

    def __init__(self, label: str, stream: TextIO | None = None, period: float | None = None,
                 clock: Callable[[], float] = time.monotonic) -> None:
        self.label, self.clock = label, clock
        self.period = PERIOD if period is None else period
        self.stream = sys.stderr if stream is None else stream
        self.enabled = bool(getattr(self.stream, "isatty", lambda: False)())
        self.last = clock()
        self.lines = 0

    def __call__(self, done: int, total: int) -> None:
        if not self.enabled or total <= 0:
            return
        now = self.clock()
        if now - self.last >= self.period:
            self.stream.write(f"\r{self.label}: {100.0 * done / total:5.1f} %")
            self.stream.flush()
            self.last, self.lines = now, self.lines + 1

    def finish(self) -> None:
        """End the progress line (if one was written) so the next output starts clean."""
        if self.lines:
            self.stream.write("\r\033[K")
            self.stream.flush()


@contextmanager
def elapsed(label: str, stream: TextIO | None = None, after: float = 1.0) -> Iterator[None]:
    """While the block runs, ``label ... N s`` on a terminal stderr every second once it has
    taken more than ``after`` s (a job whose share done is unknown)."""
    stream = sys.stderr if stream is None else stream
    if not getattr(stream, "isatty", lambda: False)():
        yield
        return
    done = threading.Event()
    start = time.monotonic()

    def tick() -> None:
        wrote = False
        while not done.wait(after if not wrote else 1.0):
            stream.write(f"\r{label} ... {time.monotonic() - start:.0f} s")
            stream.flush()
            wrote = True
        if wrote:
            stream.write("\r\033[K")
            stream.flush()

    thread = threading.Thread(target=tick, daemon=True)
    thread.start()
    try:
        yield
    finally:
        done.set()
        thread.join()
