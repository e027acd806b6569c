"""``RunOutcome``: one run, what it measured and where it was recorded."""

from __future__ import annotations

from dataclasses import dataclass

from scenarios.evaluation.metrics import RunMetrics
from scenarios.simulation.runlog import RunLog


@dataclass(frozen=True)
class RunOutcome:
    """A finished run: the controller's name, its metrics, the ``.rrd`` path (``None`` when not
    recorded) and the full log. Picklable, so a run can come back from a worker process."""

    controller: str
    metrics: RunMetrics
    recording: str | None
    log: RunLog
