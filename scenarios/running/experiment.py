"""One run and a comparison of all five controllers: simulate, measure, record.

``run_one`` takes only picklable values (a Scenario, a controller name, a seed, a path) and
returns a picklable ``RunOutcome``, so campaigns can fan runs out to worker processes.
The recording is written whatever happened: a diverged or interrupted run leaves a valid
``.rrd`` holding every step completed.
"""

from __future__ import annotations

import shutil
import signal
import threading
from collections.abc import Callable, Iterator
from contextlib import contextmanager
from pathlib import Path
from typing import TYPE_CHECKING

import numpy as np

from controllers.base import Controller
from moving_slide.errors import BadInput, StateError
from robot import MovingSlide
from scenarios.definition.files import NAME_MAX, check_path_encodable
from scenarios.definition.reference import scenario_reference
from scenarios.definition.settings import CONTROLLERS, Scenario
from scenarios.evaluation.metrics import RunMetrics, run_metrics
from scenarios.evaluation.outcome import RunOutcome
from scenarios.evaluation.split import NO_SPLIT, error_split
from scenarios.output.run_settings import run_settings
from scenarios.simulation.build import build_controller, check_buildable
from scenarios.simulation.loop import simulate
from scenarios.simulation.runlog import RunLog
from scenarios.simulation.twin import noise_free_twin

if TYPE_CHECKING:  # annotations only
    from synthesis.result import SynthesisResult


def check_output_path(path: Path | None) -> None:
    """BadInput before any work if a recording could not be written at ``path``."""
    if path is None:
        return
    check_path_encodable("recording", path)
    if len(path.name.encode("utf-8")) + len("..12345678.partial") > NAME_MAX:
        raise BadInput(f"recording {str(path)!r}: file name of {len(path.name.encode())} bytes, "
                         f"allowed <= {NAME_MAX - len('..12345678.partial')}")
    folder = path.parent if str(path.parent) else Path(".")
    if folder.exists() and not folder.is_dir():
        raise BadInput(f"recording {str(path)!r}: {str(folder)!r} is a file, not a folder")
    if not folder.is_dir():
        raise BadInput(f"recording {str(path)!r}: folder {str(folder)!r} does not exist")
    if path.exists() and path.is_dir():
        raise BadInput(f"recording {str(path)!r}: is a folder, expected a .rrd file path")
    probe = folder / f".moving-slide-write-test-{np.random.default_rng().integers(1 << 62)}"
    try:
        probe.touch()
        probe.unlink()
    except OSError as error:
        raise BadInput(f"recording {str(path)!r}: folder is not writable ({error.strerror})") from None


def write_recording(path: Path, log: RunLog, link_points: np.ndarray | None,
                    reference_path: np.ndarray | None, *, settings: dict[str, str] | None = None,
                    metrics: RunMetrics | None = None) -> Path:
    """``scenarios.output.recording.write_recording``, imported on first use: a run without
    a recording imports no Rerun."""
    from scenarios.output.recording import write_recording as write
    return write(path, log, link_points, reference_path, settings=settings, metrics=metrics)


def _link_points(slide: MovingSlide, y: np.ndarray) -> np.ndarray | None:
    try:
        return slide.link_points(y) if y.shape[0] else None
    except StateError:  # a diverged run's last poses may be out of reach: draw no robot
        return None


DEFERRED_SIGNALS = (signal.SIGINT, signal.SIGTERM, signal.SIGHUP)


class InterruptedAfterRun(KeyboardInterrupt):
    """A stop signal (Ctrl-C, SIGTERM, SIGHUP) while a run that had not been interrupted was
    being recorded: the recording was finished first; ``outcome`` is the run's, ``signal``
    the signal's number."""

    def __init__(self, outcome: RunOutcome, number: int = signal.SIGINT) -> None:
        super().__init__()
        self.outcome = outcome
        self.signal = number


@contextmanager
def _signals_deferred() -> Iterator[list[int]]:
    """Hold the stop signals back while the block runs (so a recording is never left
    half-written); yields the list of signals that arrived meanwhile. No-op off the main
    thread, where Python delivers no signals anyway."""
    pending: list[int] = []
    if threading.current_thread() is not threading.main_thread():
        yield pending
        return
    previous = {number: signal.signal(number, lambda n, frame: pending.append(n))
                for number in DEFERRED_SIGNALS}
    try:
        yield pending
    finally:
        for number, handler in previous.items():
            signal.signal(number, handler)


def run_one(scenario: Scenario, controller: str | Controller, seed: int,
            out: Path | None = None, *, gains: SynthesisResult | None = None,
            record_if: Callable[[RunLog], bool] | None = None, twin: bool = True,
            progress: Callable[[int, int], None] | None = None) -> RunOutcome:
    """Simulate one controller on a scenario against MuJoCo, measure the run, record it.

    Parameters
    ----------
    scenario : Scenario
        What to run: trajectory, disturbances, timing, robot, limits and the controllers' settings.
    controller : str or Controller
        A registered name (``controllers.registry.CONTROLLERS``), built with the scenario's
        settings for it, or an object of your own that follows the
        ``controllers.base.Controller`` protocol (``name``, ``horizon``, ``reset()``,
        ``step(x, r)``, ``diagnostics()``).
    seed : int
        Seed of the disturbances: the same seed draws the same samples whatever the controller.
    out : Path, optional
        The ``.rrd`` recording to write (its folder is created); ``None``: no recording,
        and Rerun is not imported.
    gains : SynthesisResult, optional
        A static controller's design, when the caller has it (campaigns).
    record_if : callable, optional
        Record only runs whose log passes it (a campaign's ``--record failed``).
    twin : bool
        With a registered controller and some disturbance on, the metrics carry the error
        split against the noise-free twin (``metrics.split``; cached per scenario and
        controller, :mod:`scenarios.simulation.twin`); False: no split (faster).
    progress : callable, optional
        ``progress(k, steps)`` as the run goes (see ``simulate``); a terminal's progress line.

    Returns
    -------
    RunOutcome
        ``controller`` (the name), ``metrics`` (``RunMetrics``), ``recording`` (the path or
        ``None``) and ``log`` (the ``RunLog``: every step completed; ``log.status`` says
        "completed", "diverged at t = ...: why" or "interrupted").

    Raises
    ------
    BadInput
        An unknown controller name, or ``out`` cannot be written (before any work).
    SynthesisError
        A static gain could not be synthesised.

    Examples
    --------
    >>> from scenarios.definition.disturbances import Disturbances, WhiteStream
    >>> from scenarios.definition.settings import Scenario
    >>> from scenarios.definition.trajectory import STrajectory
    >>> short = Scenario(name="short", trajectory=STrajectory(rest=0.1, motion=1.0, ramp=0.25),
    ...                  disturbance=Disturbances(measurement=WhiteStream(std=5e-5, windows=((0.5, 0.7),))))
    >>> outcome = run_one(short, "mpc", seed=1)
    >>> outcome.log.status, outcome.log.steps
    ('completed', 121)
    >>> 0.0 < outcome.metrics.rms_position_error < short.limits.max_position_error   # [m]
    True
    """
    if isinstance(controller, str):
        check_buildable(controller, scenario)
    if out is not None:
        folder = Path(out).parent
        try:
            if not folder.exists():
                folder.mkdir(parents=True)
        except OSError as error:
            raise BadInput(f"recording {str(out)!r}: cannot create folder {str(folder)!r} "
                             f"({error.strerror})") from None
        check_output_path(Path(out))
    slide = MovingSlide(scenario.robot.parameters)   # the controllers' nominal model
    reference = scenario_reference(scenario)
    law = (build_controller(controller, scenario, slide, gains) if isinstance(controller, str)
           else controller)
    log = simulate(scenario, law, seed, slide, reference, progress)
    split = NO_SPLIT
    if (twin and isinstance(controller, str) and scenario.disturbance.active()
            and log.status != "interrupted"):
        entry = scenario.controllers.entry(controller)
        split = error_split(log, noise_free_twin(scenario, controller, gains, seed), entry.Qy, entry.Qu)
    metrics = run_metrics(log, split)   # before the recording: its run panel shows them
    recording, pending = None, []
    if out is not None and (record_if is None or record_if(log)):
        with _signals_deferred() as pending:
            write_recording(out, log, _link_points(slide, log.y), reference.path,
                            settings=run_settings(scenario, law.name, seed,
                                                  registered=isinstance(controller, str)),
                            metrics=metrics)
        recording = str(out)
    outcome = RunOutcome(controller=law.name, metrics=metrics, recording=recording, log=log)
    if pending and log.status != "interrupted":
        raise InterruptedAfterRun(outcome, pending[0])
    return outcome


def recording_path(folder: Path | None, scenario: Scenario, controller: str, seed: int,
                   tag: str = "") -> Path | None:
    """``FOLDER/NAME[-TAG]-CONTROLLER-seedN.rrd`` (``tag``: 'baseline' for a baseline run whose
    name is the scenario's own, so the two never overwrite each other)."""
    if folder is None:
        return None
    return folder / f"{scenario.name}{'-' + tag if tag else ''}-{controller}-seed{seed}.rrd"


RECORDING_BYTES_PER_STEP = 2500  # measured ~2 KB a step (scenarios.definition.settings.MAX_STEPS)


def check_recordings(paths: list[Path], steps: int) -> None:
    """ValueError before any work unless every recording of an invocation can be written:
    unique names, no folder in the way, a writable folder, and room on the disk for all."""
    seen: set[Path] = set()
    for path in paths:
        if path in seen:
            raise BadInput(f"recording {str(path)!r}: two runs of this command would write the "
                             f"same recording")
        seen.add(path)
        check_output_path(path)
    for folder in {path.parent for path in paths}:
        need = steps * RECORDING_BYTES_PER_STEP * sum(p.parent == folder for p in paths)
        free = shutil.disk_usage(folder if str(folder) else ".").free
        if free < need:
            raise BadInput(f"folder {str(folder)!r}: {free} bytes free, the recordings need about "
                             f"{need} ({RECORDING_BYTES_PER_STEP} bytes a step)")


def compare(scenario: Scenario, seed: int, folder: Path | None = None,
            controllers: tuple[str, ...] = CONTROLLERS, progress=None, tag: str = "",
            twin: bool = True, steps=None) -> dict[str, RunOutcome]:
    """Several controllers on the same scenario and seed (hence the same disturbances), one
    after another, each as :func:`run_one` (``twin``: the error split, as there).

    Parameters
    ----------
    scenario : Scenario
    seed : int
        Seed of the disturbances, the same for every controller.
    folder : Path, optional
        Where to write one ``SCENARIO-CONTROLLER-seedN.rrd`` per run; ``None``: no recordings.
    controllers : tuple of str
        Registered names; default every registered controller, in registry order.
    progress : callable, optional
        ``progress(name, outcome)`` after each run (also for a run whose recording was being
        written when Ctrl-C came: then it re-raises).
    steps : callable, optional
        ``steps(name)`` returns the ``progress(k, steps)`` callback of that run (see
        :func:`run_one`).

    Returns
    -------
    dict of str to RunOutcome
        In run order; it stops after the first interrupted run. The paper's claims are
        ``scenarios.evaluation.claims.evaluate`` of the outcomes' metrics and logs.

    Examples
    --------
    >>> from scenarios.definition.disturbances import Disturbances, WhiteStream
    >>> from scenarios.definition.settings import Scenario
    >>> from scenarios.definition.trajectory import STrajectory
    >>> short = Scenario(name="short", trajectory=STrajectory(rest=0.1, motion=1.0, ramp=0.25),
    ...                  disturbance=Disturbances(measurement=WhiteStream(std=5e-5, windows=((0.5, 0.7),))))
    >>> outcomes = compare(short, seed=1, controllers=("mpc", "h2"))
    >>> {name: o.log.status for name, o in outcomes.items()}
    {'mpc': 'completed', 'h2': 'completed'}
    >>> bool(outcomes["mpc"].log.measured[0, 0] - outcomes["mpc"].log.y[0, 0]
    ...      == outcomes["h2"].log.measured[0, 0] - outcomes["h2"].log.y[0, 0])   # same noise
    True
    """
    for name in controllers:
        check_buildable(name, scenario)
    outcomes: dict[str, RunOutcome] = {}
    for name in controllers:
        try:
            outcome = run_one(scenario, name, seed, recording_path(folder, scenario, name, seed, tag),
                              twin=twin, progress=None if steps is None else steps(name))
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
