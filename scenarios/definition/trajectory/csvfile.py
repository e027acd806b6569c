"""A recorded motion: a CSV file with the header ``t,x,y,psi`` (s, m, m, rad), one sample a
line, followed through an interpolating quintic spline.

The spline passes through every sample (no smoothing: the file is taken as the reference)
and its velocity and acceleration are zero at the first and the last sample, so the
platform starts and ends at rest without a jump in acceleration; a quintic spline is C4, so
the reference is C2 throughout (rests included) and the torques stay finite. The samples must
have strictly increasing times and be dense enough for the spline to follow the recorded
motion and not invent its own between them: no gap longer than MAX_GAP_PERIODS control
periods. The motion is preceded and followed by ``rest`` seconds at rest.
"""

from __future__ import annotations

import csv
import math
from dataclasses import dataclass, field
from functools import cached_property
from pathlib import Path
from typing import Any

import numpy as np
from scipy.interpolate import BSpline, make_interp_spline

from moving_slide.errors import BadInput
from scenarios.definition.tables import did_you_mean
from scenarios.definition.trajectory.base import Trajectory, check_non_negative

COLUMNS = ("t", "x", "y", "psi")
MAX_GAP_PERIODS = 10  # the largest allowed time between samples, in control periods Ts


@dataclass(frozen=True)
class CsvTrajectory(Trajectory):
    """The samples of ``file`` (kept here, so that the scenario is the data), with rests.

    Examples
    --------
    >>> c = CsvTrajectory(file="made.csv", samples=((0.0, 0.0, 0.0, 0.0), (1.0, 0.01, 0.0, 0.1)))
    >>> c.duration, c.sample(0.1).y[-1].round(3).tolist()  # 1 s between samples: Ts >= 0.1 s
    (2.0, [0.01, 0.0, 0.1])
    """

    file: str = ""
    rest: float = 0.5                                   # [s] at rest before and after
    samples: tuple[tuple[float, float, float, float], ...] = ()  # rows (t, x, y, psi)
    lines: tuple[int, ...] = ()                         # the file's line of each row
    kind: str = field(default="csv", init=False)

    def __post_init__(self) -> None:
        check_non_negative("rest", self.rest, "s")
        if len(self.samples) < 2:
            raise BadInput(f"{self.file}: must hold at least 2 samples after the header "
                             f"{','.join(COLUMNS)}, got {len(self.samples)}")
        if self.lines and len(self.lines) != len(self.samples):
            raise BadInput(f"lines: {len(self.lines)} line numbers for {len(self.samples)} samples")
        t = self.table[:, 0]
        for k in range(1, t.size):
            if not t[k] > t[k - 1]:
                raise BadInput(f"{self._at(k)}: t = {t[k]:g} s does not increase (the sample "
                                 f"before has t = {t[k - 1]:g} s); times must increase strictly")

    def _at(self, k: int) -> str:
        return f"{self.file} line {self.lines[k] if self.lines else k + 2}"

    @cached_property
    def table(self) -> np.ndarray:
        return np.array(self.samples, dtype=float)

    @cached_property
    def spline(self) -> BSpline:
        t = self.table[:, 0]
        at_rest = [(1, np.zeros(3)), (2, np.zeros(3))]
        return make_interp_spline(t - t[0], self.table[:, 1:], k=5, bc_type=(at_rest, at_rest))

    @property
    def motion(self) -> float:
        return float(self.table[-1, 0] - self.table[0, 0])

    @property
    def duration(self) -> float:
        return 2 * self.rest + self.motion

    def check_period(self, Ts: float) -> None:
        """Also: no gap between samples longer than MAX_GAP_PERIODS Ts (the first one named)."""
        super().check_period(Ts)
        gaps = np.diff(self.table[:, 0])
        k = int(np.argmax(gaps > MAX_GAP_PERIODS * Ts + 1e-12))
        if gaps[k] > MAX_GAP_PERIODS * Ts + 1e-12:
            raise BadInput(f"{self._at(k + 1)}: {gaps[k]:g} s after the sample before, allowed "
                             f"<= {MAX_GAP_PERIODS} Ts = {MAX_GAP_PERIODS * Ts:g} s (record faster)")

    def evaluate(self, t: np.ndarray) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
        tau = np.clip(np.asarray(t, dtype=float) - self.rest, 0.0, self.motion)
        moving = ((tau > 0.0) & (tau < self.motion))[:, None]
        return self.spline(tau), self.spline(tau, 1) * moving, self.spline(tau, 2) * moving

    @property
    def marks(self) -> tuple[tuple[float, str], ...]:
        return ((self.rest, Path(self.file).name), (self.rest + self.motion, "stop"))

    @classmethod
    def from_table(cls, table: dict[str, Any], where: str, folder: Path) -> CsvTrajectory:
        """Read ``file`` (relative to the scenario's folder); errors name the file and line."""
        allowed = ("file", "rest")
        for key in table:
            if key not in allowed:
                raise BadInput(f"{where}.{key}: unknown key{did_you_mean(key, allowed)}; "
                                 f"allowed: kind, {', '.join(allowed)}")
        name = table.get("file")
        if not isinstance(name, str) or not name:
            raise BadInput(f"{where}.file: expected the path of a CSV file (relative to the "
                             f"scenario file), got {name!r}")
        rest = table.get("rest", cls.rest)
        if isinstance(rest, bool) or not isinstance(rest, (int, float)):
            raise BadInput(f"{where}.rest: expected a number, got {rest!r}")
        try:
            samples, lines = read_samples(folder / name, name)
            return cls(file=name, rest=float(rest), samples=samples, lines=lines)
        except ValueError as error:
            raise BadInput(f"{where}.{error}" if str(error).startswith("file:") else f"{where}: {error}") from None


def read_samples(path: Path, name: str) -> tuple[tuple[tuple[float, float, float, float], ...], tuple[int, ...]]:
    """Rows (t, x, y, psi) of the CSV file and their line numbers; ValueError naming the file
    (as ``name``) and the line. Blank lines are skipped."""
    try:
        text = path.read_text(encoding="utf-8")
    except FileNotFoundError:
        raise BadInput(f"file: {name!r} does not exist (looked for {str(path)!r})") from None
    except (OSError, UnicodeDecodeError) as error:
        raise BadInput(f"file: {name!r} cannot be read as UTF-8 text ({error})") from None
    samples, lines, header = [], [], False
    for number, line in enumerate(text.splitlines(), start=1):
        cells = [cell.strip() for cell in next(csv.reader([line]), [])]
        if not any(cells):
            continue
        if not header:
            if tuple(cell.lower() for cell in cells) != COLUMNS:
                raise BadInput(f"{name} line {number}: the header must be {','.join(COLUMNS)} "
                                 f"(s, m, m, rad), got {line.strip()!r}")
            header = True
            continue
        try:
            values = tuple(float(cell) for cell in cells)
        except ValueError:
            values = ()
        if len(values) != len(COLUMNS) or not all(map(math.isfinite, values)):
            raise BadInput(f"{name} line {number}: expected 4 finite numbers t, x, y, psi, "
                             f"got {line.strip()!r}")
        samples.append(values)
        lines.append(number)
    if not header:
        raise BadInput(f"{name}: empty; expected the header {','.join(COLUMNS)} and samples")
    return tuple(samples), tuple(lines)
