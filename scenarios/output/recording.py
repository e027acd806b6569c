"""The Rerun recording of one run: an ``.rrd`` holding the time series of a :class:`RunLog`,
the robot drawn in the plane, and an embedded blueprint laid out like the paper's Fig. 3.

Timelines: ``time`` (duration, seconds, ``log.t``) and ``step`` (sequence, k). Entity
hierarchy (paths written without the leading ``/``):

=============================  ===========================================================
``meta/run``                   static TextDocument: scenario, controller, seed, status, the simulated robot, ...
``pose/reference/{x,y,psi}``   Scalars, reference pose r_k, one row per step
``pose/actual/{x,y,psi}``      Scalars, true platform pose y_k
``error/{x,y,psi}``            Scalars, tracking error y_k - r_k
``torque/{u1,u2,u3,u4}``       Scalars, drive torques [N m]
``disturbance/<stream>``       Scalars (N, channels), each active stream in its own units
``disturbance/process_wrench`` Scalars (N, 6), the wrench pulse pair realising B_xw w [N, N m]
``loop/violation``             Scalars, loop-closure violation [m]
``extras/<name>``              Scalars, one entity per ``log.extras`` entry (e.g. ``q_y``)
``robot/platform/actual``      Points2D, platform centre per step
``robot/platform/reference``   Points2D, reference position per step
``robot/platform/outline``     LineStrips2D, closed strip through the 4 pins per step
``robot/chains``               LineStrips2D, 4 strips [base, elbow, pin] per step
``robot/reference_path``       static LineStrips2D of the reference path
``robot/travelled_path``       static LineStrips2D of ``log.y[:, :2]`` (the whole run)
``events/marks``               TextLog at each segment mark
``events/noise_windows``       TextLog at the start and the end of each noise window
=============================  ===========================================================

``robot`` carries a static y-flip transform (the Rerun 2D view draws +y downwards); the
logged coordinates themselves are the robot's. A zero-row RunLog (a run stopped before its
first step) is recorded too: the file then holds only the static parts, the events and the
blueprint. :func:`expected_rows` says which entities a file must hold and with how many rows;
:func:`read_recording_summary` reads that back.
"""

from __future__ import annotations

import shutil
import uuid
from pathlib import Path
from typing import TypedDict

import numpy as np
import pyarrow as pa
import rerun as rr
import rerun.blueprint as rrb
from rerun.chunk import RrdReader

from moving_slide.errors import BadInput
from scenarios.definition.files import write_atomically
from scenarios.simulation.runlog import RunLog

APPLICATION_ID = "moving-slide"
TIME = "time"
STEP = "step"

AXES = ("x", "y", "psi")
DRIVES = ("u1", "u2", "u3", "u4")
META = "meta/run"
SCALAR_SERIES: tuple[str, ...] = (
    *(f"pose/reference/{a}" for a in AXES),
    *(f"pose/actual/{a}" for a in AXES),
    *(f"error/{a}" for a in AXES),
    *(f"torque/{u}" for u in DRIVES),
    "loop/violation",
)
EXTRAS = "extras"
ROBOT = "robot"
PLATFORM_ACTUAL = "robot/platform/actual"
PLATFORM_REFERENCE = "robot/platform/reference"
PLATFORM_OUTLINE = "robot/platform/outline"
CHAINS = "robot/chains"
REFERENCE_PATH = "robot/reference_path"
TRAVELLED_PATH = "robot/travelled_path"
DISTURBANCE = "disturbance"
PROCESS_WRENCH = "disturbance/process_wrench"
MARKS = "events/marks"
NOISE_WINDOWS = "events/noise_windows"

_CHAIN_COLORS = np.array([[230, 85, 13], [49, 130, 189], [49, 163, 84], [117, 107, 177]], dtype=np.uint8)
_THIN = rr.components.Radius.ui_points(1.5)


class RecordingSummary(TypedDict):
    rows: dict[str, int]      # entity path -> number of temporal rows (0: static only)
    static: list[str]         # entities with static data
    has_blueprint: bool       # a blueprint store with a viewport is embedded
    complete: bool            # the footer (chunk manifest) was written: the stream was closed
    recording_id: str


def extras_path(name: str) -> str:
    """Entity of the ``log.extras`` series ``name``."""
    return f"{EXTRAS}/{name}"


def disturbance_path(stream: str) -> str:
    """Entity of the disturbance stream ``stream`` (its samples in its own units)."""
    return f"{DISTURBANCE}/{stream}"


PULSE_LABELS = tuple(f"{c} {half} [{u}]" for half in ("1st half", "2nd half")
                     for c, u in (("Fx", "N"), ("Fy", "N"), ("Mz", "N m")))


def _disturbance_series(log: RunLog) -> dict[str, tuple[np.ndarray, tuple[str, ...]]]:
    """Entity -> (values, legend labels with units) of every recorded disturbance series."""
    series = {disturbance_path(name): (values, log.disturbance_labels.get(name, ()))
              for name, values in log.disturbances.items()}
    if "process" in log.disturbances and log.process_wrench is not None:
        series[PROCESS_WRENCH] = (log.process_wrench.reshape(log.steps, 6), PULSE_LABELS)
    return series


def expected_rows(log: RunLog, *, with_links: bool, with_reference_path: bool) -> dict[str, int]:
    """Every entity :func:`write_recording` writes for ``log``, with its number of temporal rows."""
    rows = {META: 0, ROBOT: 0}
    if with_reference_path:
        rows[REFERENCE_PATH] = 0
    if log.steps:
        per_step = [*SCALAR_SERIES, *map(extras_path, log.extras), *_disturbance_series(log),
                    PLATFORM_ACTUAL, PLATFORM_REFERENCE]
        if with_links:
            per_step += [CHAINS, PLATFORM_OUTLINE]
        rows |= dict.fromkeys(per_step, log.steps) | {TRAVELLED_PATH: 0}
    if log.marks:
        rows[MARKS] = len(log.marks)
    if log.noise_windows:
        rows[NOISE_WINDOWS] = 2 * len(log.noise_windows)
    return rows


def _check(log: RunLog, link_points: np.ndarray | None, reference_path: np.ndarray | None) -> None:
    """ValueError naming the field whose shape does not fit ``log.steps`` rows."""
    n = log.steps
    shapes = {
        "t": (log.t, (n,)), "reference": (log.reference, (n, 3)), "y": (log.y, (n, 3)),
        "u": (log.u, (n, 4)),
        "loop_violation": (log.loop_violation, (n,)),
    }
    for name, (array, shape) in shapes.items():
        if np.shape(array) != shape:
            raise BadInput(f"RunLog.{name} has shape {np.shape(array)}, expected {shape} (steps={n})")
    for name, array in log.disturbances.items():
        if np.ndim(array) != 2 or np.shape(array)[0] != n:
            raise BadInput(f"RunLog.disturbances[{name!r}] has shape {np.shape(array)}, expected ({n}, k)")
    for name, array in log.extras.items():
        if np.ndim(array) not in (1, 2) or np.shape(array)[0] != n:
            raise BadInput(f"RunLog.extras[{name!r}] has shape {np.shape(array)}, expected ({n},) or ({n}, k)")
    if link_points is not None and np.shape(link_points) != (n, 4, 3, 2):
        raise BadInput(f"link_points has shape {np.shape(link_points)}, expected ({n}, 4, 3, 2)")
    if reference_path is not None and (np.ndim(reference_path) != 2 or np.shape(reference_path)[1] != 2):
        raise BadInput(f"reference_path has shape {np.shape(reference_path)}, expected (M, 2)")


def robot_bounds(link_points: np.ndarray | None) -> rrb.VisualBounds2D | None:
    """The robot view's initial extent: every drawn joint with a 10 % margin, in the view's
    coordinates (y flipped by the ``robot`` transform, so that y points up on screen)."""
    if link_points is None or link_points.size == 0:
        return None
    low, high = link_points.reshape(-1, 2).min(axis=0), link_points.reshape(-1, 2).max(axis=0)
    pad = 0.1 * float(np.max(high - low))
    return rrb.VisualBounds2D(x_range=[low[0] - pad, high[0] + pad], y_range=[-high[1] - pad, -low[1] + pad])


def blueprint(with_extras: bool, bounds: rrb.VisualBounds2D | None = None) -> rrb.Blueprint:
    """Robot plane on the left; on the right the Fig. 3 panels (errors, torques, noise) and a
    tab with the pose against its reference and the diagnostics."""
    fig3 = rrb.Vertical(
        *(rrb.TimeSeriesView(name=f"error {a}", origin=f"/error/{a}") for a in AXES),
        rrb.TimeSeriesView(name="torques u1-u4 [N m]", origin="/torque"),
        rrb.TimeSeriesView(name="disturbances (own units)", origin=f"/{DISTURBANCE}"),
        name="Fig. 3",
    )
    diagnostics = rrb.Vertical(
        *(rrb.TimeSeriesView(name=f"pose {a}", contents=[f"/pose/reference/{a}", f"/pose/actual/{a}"]) for a in AXES),
        rrb.TimeSeriesView(name="loop-closure violation [m]", origin="/loop"),
        *([rrb.TimeSeriesView(name="extras", origin=f"/{EXTRAS}")] if with_extras else []),
        name="pose & diagnostics",
    )
    robot = rrb.Vertical(
        rrb.Spatial2DView(name="robot (plane, y up)", origin="/", contents=f"/{ROBOT}/**",
                          visual_bounds=bounds),
        rrb.Tabs(rrb.TextDocumentView(name="run", origin=f"/{META}"),
                 rrb.TextLogView(name="events", origin="/events")),
        row_shares=[3, 1],
    )
    return rrb.Blueprint(rrb.Horizontal(robot, rrb.Tabs(fig3, diagnostics), column_shares=[2, 3]),
                         rrb.TimePanel(timeline=TIME))


def _metadata(log: RunLog) -> str:
    rows = {
        "scenario": log.scenario, "controller": log.controller, "seed": log.seed, "status": log.status,
        "Ts [s]": log.Ts, "steps": log.steps, "wall time [s]": f"{log.wall_s:.3f}",
        "marks": ", ".join(f"{t:g} s {label}" for t, label in log.marks) or "-",
        "noise windows": ", ".join(f"{a:g}-{b:g} s" for a, b in log.noise_windows) or "-",
        **{f"simulated robot: {key}": value for key, value in log.robot.items()},
    }
    return "# Run\n\n| field | value |\n| --- | --- |\n" + "".join(f"| {k} | {v} |\n" for k, v in rows.items())


def _send_scalars(rec: rr.RecordingStream, path: str, index: list[rr.TimeColumn], values: np.ndarray,
                  labels: tuple[str, ...] = ()) -> None:
    """One scalar series (N,) or (N, k): the column, and its legend names as static data."""
    names = ([path] if values.ndim == 1 else list(labels) if labels
             else [f"{path}[{i}]" for i in range(values.shape[1])])
    rec.log(path, rr.SeriesLines(names=names), static=True)
    rec.send_columns(path, indexes=index, columns=rr.Scalars.columns(scalars=values))


def _send_events(rec: rr.RecordingStream, path: str, times: list[float], texts: list[str], level: str,
                 Ts: float) -> None:
    if not times:
        return
    index = [rr.TimeColumn(TIME, duration=times),
             rr.TimeColumn(STEP, sequence=np.rint(np.asarray(times) / Ts).astype(np.int64))]
    rec.send_columns(path, indexes=index, columns=rr.TextLog.columns(text=texts, level=[level] * len(texts)))


def _send_robot(rec: rr.RecordingStream, log: RunLog, index: list[rr.TimeColumn],
                link_points: np.ndarray | None) -> None:
    rec.send_columns(PLATFORM_ACTUAL, indexes=index, columns=rr.Points2D.columns(positions=log.y[:, :2]))
    rec.send_columns(PLATFORM_REFERENCE, indexes=index,
                     columns=rr.Points2D.columns(positions=log.reference[:, :2]))
    rec.log(PLATFORM_REFERENCE, rr.Points2D.from_fields(colors=[128, 128, 128],
                                                        radii=rr.components.Radius.ui_points(4.0)), static=True)
    rec.log(TRAVELLED_PATH, rr.LineStrips2D([log.y[:, :2]], colors=[20, 20, 20], radii=_THIN), static=True)
    if link_points is None:
        return
    n = log.steps
    strips = rr.LineStrips2D.columns(strips=link_points.reshape(n * 4, 3, 2)).partition(np.full(n, 4))
    rec.send_columns(CHAINS, indexes=index, columns=strips)
    rec.log(CHAINS, rr.LineStrips2D.from_fields(colors=_CHAIN_COLORS, radii=rr.components.Radius.ui_points(2.5)),
            static=True)
    pins = link_points[:, :, 2, :]
    outline = np.concatenate([pins, pins[:, :1]], axis=1)  # (N, 5, 2): closed through the 4 pins
    rec.send_columns(PLATFORM_OUTLINE, indexes=index, columns=rr.LineStrips2D.columns(strips=outline))
    rec.log(PLATFORM_OUTLINE, rr.LineStrips2D.from_fields(colors=[0, 0, 0], radii=rr.components.Radius.ui_points(2.5)),
            static=True)


def write_recording(
    path: Path,
    log: RunLog,
    link_points: np.ndarray | None,
    reference_path: np.ndarray | None,
) -> Path:
    """Write ``log`` to the ``.rrd`` file ``path`` through a recording stream of its own; the
    file is complete (footer written) on return. Raises ValueError on inconsistent shapes and
    OSError if the file cannot be written (disk full): it is written beside ``path`` and
    renamed when whole, so ``path`` never holds a truncated recording."""
    _check(log, link_points, reference_path)
    path = Path(path)
    path.parent.mkdir(parents=True, exist_ok=True)
    return write_atomically(path, lambda partial: _write_stream(partial, path, log, link_points,
                                                               reference_path))


def _write_stream(partial: Path, path: Path, log: RunLog, link_points: np.ndarray | None,
                  reference_path: np.ndarray | None) -> None:
    rec = rr.RecordingStream(APPLICATION_ID, recording_id=uuid.uuid4())
    rec.save(partial)
    try:
        rec.send_blueprint(blueprint(with_extras=bool(log.extras), bounds=robot_bounds(link_points)),
                           make_active=True, make_default=True)
        rec.send_recording_name(f"{log.scenario} / {log.controller} / seed {log.seed}")
        rec.log(META, rr.TextDocument(_metadata(log), media_type=rr.MediaType.MARKDOWN), static=True)
        rec.log(ROBOT, rr.Transform3D(scale=[1.0, -1.0, 1.0]), static=True)
        if reference_path is not None:
            rec.log(REFERENCE_PATH, rr.LineStrips2D([reference_path], colors=[160, 160, 160], radii=_THIN), static=True)
        if log.steps:
            index = [rr.TimeColumn(TIME, duration=log.t), rr.TimeColumn(STEP, sequence=np.arange(log.steps))]
            stacked = np.column_stack([log.reference, log.y, log.error, log.u, log.loop_violation])
            for series, values in zip(SCALAR_SERIES, stacked.T, strict=True):
                _send_scalars(rec, series, index, values)
            for name, values in log.extras.items():
                _send_scalars(rec, extras_path(name), index, np.asarray(values, dtype=np.float64))
            for entity, (values, labels) in _disturbance_series(log).items():
                _send_scalars(rec, entity, index, np.asarray(values, dtype=np.float64), labels)
            _send_robot(rec, log, index, link_points)
        _send_events(rec, MARKS, [t for t, _ in log.marks], [label for _, label in log.marks], "INFO", log.Ts)
        _send_events(
            rec, NOISE_WINDOWS,
            [t for window in log.noise_windows for t in window],
            [f"noise window {i + 1} {edge} ({a:g}-{b:g} s)" for i, (a, b) in enumerate(log.noise_windows)
             for edge in ("start", "end")],
            "WARN", log.Ts,
        )
        rec.flush()
    except RuntimeError as error:  # Rerun's file writer failed: disk full or an I/O error
        free = shutil.disk_usage(path.parent).free
        raise OSError(f"cannot write the recording {path}: {error} ({free} bytes free in "
                      f"{path.parent})") from None
    finally:
        rec.disconnect()


def read_recording_summary(path: Path) -> RecordingSummary:
    """Entities of the recording in ``path`` with their temporal row counts (internal ``__``
    entities left out), whether a blueprint is embedded and whether the file is complete.
    A truncated file raises RuntimeError (from the reader)."""
    reader = RrdReader(path)
    rows: dict[str, int] = {}
    static: set[str] = set()
    for chunk in reader.stream():
        entity = chunk.entity_path.lstrip("/")
        if entity.startswith("__"):
            continue
        rows[entity] = rows.get(entity, 0) + (0 if chunk.is_static else chunk.num_rows)
        if chunk.is_static:
            static.add(entity)
    has_blueprint = any(
        chunk.entity_path == "/viewport" for store in reader.blueprints() for chunk in reader.stream(store=store)
    )
    try:
        reader.store()  # needs the footer's manifest
        complete = True
    except RuntimeError:
        complete = False
    return RecordingSummary(
        rows=rows, static=sorted(static), has_blueprint=has_blueprint, complete=complete,
        recording_id=reader.recordings()[0].recording_id,
    )


def read_scalar_series(path: Path, entity: str) -> tuple[np.ndarray, np.ndarray]:
    """(time [s], values (N,) or (N, k)) of one Scalars entity, in time order."""
    times: list[np.ndarray] = []
    values: list[np.ndarray] = []
    for chunk in RrdReader(path).stream():
        if chunk.entity_path.lstrip("/") != entity or chunk.is_static:
            continue
        batch = chunk.to_record_batch()
        scalars = batch.column("Scalars:scalars")
        times.append(batch.column(TIME).cast(pa.int64()).to_numpy() / 1e9)
        values.append(scalars.flatten().to_numpy().reshape(len(scalars), -1))
    if not times:
        raise BadInput(f"no time series {entity!r} in {path}")
    t, v = np.concatenate(times), np.concatenate(values)
    order = np.argsort(t, kind="stable")
    return t[order], (v[order, 0] if v.shape[1] == 1 else v[order])
