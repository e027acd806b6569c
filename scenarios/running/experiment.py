"""One run and a comparison of all five controllers: simulate, measure, record.

``run_one`` takes only picklable values (a Scenario, a controller name, a seed, a path) and
returns a picklable ``RunOutcome``, so campaigns can fan runs out to worker processes.
The recording is written whatever happened: a diverged or interrupted run leaves a valid
``.rrd`` holding every step completed.
"""

from __future__ import annotations

from typing import TYPE_CHECKING

import signal
import threading
from collections.abc import Callable, Iterator
from contextlib import contextmanager
from pathlib import Path

import numpy as np

from robot import MovingSlide
from scenarios.simulation.build import build_controller, check_controller_name
from scenarios.definition.settings import CONTROLLERS, Scenario
from scenarios.simulation.loop import simulate
from scenarios.simulation.runlog import RunLog
from scenarios.evaluation.metrics import run_metrics
from scenarios.evaluation.split import NO_SPLIT, error_split
from scenarios.simulation.twin import noise_free_twin
from scenarios.evaluation.outcome import RunOutcome
from scenarios.output.recording import write_recording
from scenarios.definition.reference import scenario_reference

if TYPE_CHECKING:  # annotations only: synthesis.statefbk imports cvxpy
    from synthesis.statefbk import SynthesisResult


def check_output_path(path: Path | None) -> None:
    """ValueError before any work if a recording could not be written at ``path``."""
    if path is None:
        return
    folder = path.parent if str(path.parent) else Path(".")
    if folder.exists() and not folder.is_dir():
        raise ValueError(f"--out {str(path)!r}: {str(folder)!r} is a file, not a folder")
    if not folder.is_dir():
        raise ValueError(f"--out {str(path)!r}: folder {str(folder)!r} does not exist")
    if path.exists() and path.is_dir():
        raise ValueError(f"--out {str(path)!r}: is a folder, expected a .rrd file path")
    probe = folder / f".moving-slide-write-test-{np.random.default_rng().integers(1 << 62)}"
    try:
        probe.touch()
        probe.unlink()
    except OSError as error:
        raise ValueError(f"--out {str(path)!r}: folder is not writable ({error.strerror})") from None


def _link_points(slide: MovingSlide, y: np.ndarray) -> np.ndarray | None:
    try:
        return slide.link_points(y) if y.shape[0] else None
    except ValueError:  # a diverged run's last poses may be out of reach: draw no robot
        return None


class InterruptedAfterRun(KeyboardInterrupt):
    """Ctrl-C while a run that had not been interrupted was being recorded: the recording
    was finished first; ``outcome`` is the run's."""

    def __init__(self, outcome: RunOutcome) -> None:
        super().__init__()
        self.outcome = outcome


@contextmanager
def _sigint_deferred() -> Iterator[list[int]]:
    """Hold Ctrl-C back while the block runs (so a recording is never left half-written);
    yields the list of signals that arrived meanwhile. No-op off the main thread, where
    Python delivers no signals anyway."""
    pending: list[int] = []
    if threading.current_thread() is not threading.main_thread():
        yield pending
        return
    previous = signal.signal(signal.SIGINT, lambda number, frame: pending.append(number))
    try:
        yield pending
    finally:
        signal.signal(signal.SIGINT, previous)


def run_one(scenario: Scenario, controller: str, seed: int, out: Path | None, *,
            gains: SynthesisResult | None = None,
            record_if: Callable[[RunLog], bool] | None = None, twin: bool = True) -> RunOutcome:
    """Simulate ``controller`` on ``scenario`` with ``seed``; record to ``out`` if given (its
    folder is created; ValueError before any work if it cannot be written).

    ``gains``: a static controller's design, when the caller has it (campaigns); ``record_if``:
    record only runs whose log passes it (a campaign's ``--record failed``). With ``twin`` (and
    some disturbance on) the metrics carry the error split against the noise-free twin (cached
    per scenario and controller, :mod:`scenarios.simulation.twin`)."""
    check_controller_name(controller)
    if out is not None:
        folder = Path(out).parent
        try:
            if not folder.exists():
                folder.mkdir(parents=True)
        except OSError as error:
            raise ValueError(f"--out {str(out)!r}: cannot create folder {str(folder)!r} "
                             f"({error.strerror})") from None
        check_output_path(Path(out))
    slide = MovingSlide(scenario.robot.parameters)   # the controllers' nominal model
    reference = scenario_reference(scenario)
    log = simulate(scenario, build_controller(controller, scenario, slide, gains), seed, slide,
                   reference)
    recording, pending = None, []
    if out is not None and (record_if is None or record_if(log)):
        with _sigint_deferred() as pending:
            write_recording(out, log, _link_points(slide, log.y), reference.path)
        recording = str(out)
    split = NO_SPLIT
    if twin and scenario.disturbance.active() and log.status != "interrupted":
        entry = scenario.controllers.entry(controller)
        split = error_split(log, noise_free_twin(scenario, controller, gains, seed), entry.Qy, entry.Qu)
    outcome = RunOutcome(controller=controller, metrics=run_metrics(log, split), recording=recording,
                         log=log)
    if pending and log.status != "interrupted":
        raise InterruptedAfterRun(outcome)
    return outcome


def recording_path(folder: Path | None, scenario: Scenario, controller: str, seed: int) -> Path | None:
    return None if folder is None else folder / f"{scenario.name}-{controller}-seed{seed}.rrd"


def compare(scenario: Scenario, seed: int, folder: Path | None,
            controllers: tuple[str, ...] = CONTROLLERS, progress=None,
            twin: bool = True) -> dict[str, RunOutcome]:
    """All controllers on the same scenario and seed (hence the same noise), one after another.

    Stops after the first interrupted run; ``progress(name, outcome)`` is called after each
    (also for a run whose recording was being written when Ctrl-C came: then it re-raises).
    """
    outcomes: dict[str, RunOutcome] = {}
    for name in controllers:
        try:
            outcome = run_one(scenario, name, seed, recording_path(folder, scenario, name, seed), twin=twin)
        except InterruptedAfterRun as stop:
            if progress is not None:
                progress(name, stop.outcome)
            raise
        outcomes[name] = outcome
        if progress is not None:
            progress(name, outcome)
        if outcome.log.status == "interrupted":
            break
    return outcomes
