"""The Rerun recording of one run: an ``.rrd`` holding the time series of a :class:`RunLog`,
the robot drawn in the plane, a zoomed view that follows the platform, and an embedded
blueprint laid out like the paper's Fig. 3.

Timelines: ``time`` (duration, seconds, ``log.t``) and ``step`` (sequence, k). Errors and
poses are logged in mm and mrad (velocities in mm/s, mrad/s): the units are in the panel
names. Entity hierarchy (paths written without the leading ``/``):

===================================  ==============================================
``robot`` carries a static y-flip transform (the Rerun 2D view draws +y downwards); the
logged coordinates themselves are the robot's. A zero-row RunLog (a run stopped before its
first step) is recorded too: the file then holds only the static parts, the events and the
blueprint. :func:`expected_rows` says which entities a file must hold and with how many rows;
:func:`read_recording_summary` reads that back.

Long runs: beyond ``MAX_ROWS`` steps every scalar series is decimated to the minimum and
the maximum of each bucket of steps (so the torques' peaks survive) and the robot drawing to
every n-th step, which bounds a file at about ``MAX_ROWS`` rows per entity
(``benchmarks/recording.py`` measures the size per simulated minute).

Each recording has an application id of its own (``moving-slide-<scenario>-<controller>-
seed<n>``): the viewer keeps one blueprint per application id, so two recordings open
together each keep their own panels.
"""

from __future__ import annotations

import math
import re
import shutil
import uuid
from collections.abc import Mapping
from pathlib import Path
from typing import TYPE_CHECKING, TypedDict

import numpy as np
import pyarrow as pa
import rerun as rr
import rerun.blueprint as rrb
from rerun.chunk import RrdReader

from moving_slide.errors import BadInput
from scenarios.definition.files import write_atomically
from scenarios.simulation.runlog import RunLog

if TYPE_CHECKING:  # annotations only: the recording reads the metrics, imports none of their code
    from scenarios.evaluation.metrics import RunMetrics

APPLICATION_ID = "moving-slide"
TIME = "time"
STEP = "step"
MAX_ROWS = 20_000  # rows per entity before decimation: 200 s at Ts = 10 ms
ZOOM_TRAIL_S = 3.0  # the zoom view draws the path travelled in the last 3 s up to the time cursor

AXES = ("x", "y", "psi")
DRIVES = ("u1", "u2", "u3", "u4")
AXIS_UNITS = {"x": "mm", "y": "mm", "psi": "mrad"}
RATE_UNITS = {"x": "mm/s", "y": "mm/s", "psi": "mrad/s"}
MILLI = 1e3  # m -> mm, rad -> mrad
META = "meta/run"
SCALAR_SERIES: tuple[str, ...] = (
    *(f"pose/reference/{a}" for a in AXES),
    *(f"pose/actual/{a}" for a in AXES),
    *(f"pose/measured/{a}" for a in AXES),
    *(f"velocity/actual/{a}" for a in AXES),
    *(f"velocity/measured/{a}" for a in AXES),
    *(f"error/{a}" for a in AXES),
    *(f"torque/{u}" for u in DRIVES),
    "loop/violation",
)
EXTRAS = "extras"
DISTURBANCE = "disturbance"
ROBOT = "robot"
PLATFORM_ACTUAL = "robot/platform/actual"
PLATFORM_REFERENCE = "robot/platform/reference"
PLATFORM_OUTLINE = "robot/platform/outline"
CHAINS = "robot/chains"
ERROR_ARROW = "robot/error"
REFERENCE_PATH = "robot/reference_path"
TRAVELLED_PATH = "robot/travelled_path"
ZOOM = "zoom"
ZOOM_FRAME = "zoom/frame"
ZOOM_REFERENCE = "zoom/frame/reference_path"
ZOOM_TRAVELLED = "zoom/frame/travelled"
ZOOM_CENTRE = "zoom/centre"
PROCESS_WRENCH = "process_wrench"  # the stream name of the pulse pair under disturbance/
MARKS = "events/marks"
NOISE_WINDOWS = "events/noise_windows"

# Okabe & Ito's colour-blind-safe palette (https://jfly.uni-koeln.de/color/)
OKABE_ITO = {"black": (0, 0, 0), "orange": (230, 159, 0), "sky blue": (86, 180, 233),
             "bluish green": (0, 158, 115), "yellow": (240, 228, 66), "blue": (0, 114, 178),
             "vermillion": (213, 94, 0), "reddish purple": (204, 121, 167)}
REFERENCE_COLOR = OKABE_ITO["black"]
ACTUAL_COLOR = OKABE_ITO["vermillion"]
MEASURED_COLOR = OKABE_ITO["sky blue"]
DRIVE_COLORS = tuple(OKABE_ITO[c] for c in ("orange", "bluish green", "blue", "reddish purple"))
_points = rr.components.Radius.ui_points  # a radius in UI points (constant on screen)
_THIN = _points(1.5)
_UNIT = re.compile(r"^(?P<channel>.*?)\s*\[(?P<unit>[^]]*)\]$")
_MILLI_UNITS = {"m": "mm", "rad": "mrad", "m/s": "mm/s", "rad/s": "mrad/s"}
_UNIT_GROUP = {"mm": "pose", "mrad": "pose", "mm/s": "velocity", "mrad/s": "velocity"}


class RecordingSummary(TypedDict):
    rows: dict[str, int]      # entity path -> number of temporal rows (0: static only)
    static: list[str]         # entities with static data
    has_blueprint: bool       # a blueprint store with a viewport is embedded
    complete: bool            # the footer (chunk manifest) was written: the stream was closed
    recording_id: str
    application_id: str


def application_id(log: RunLog) -> str:
    """The run's own application id: the viewer keeps one blueprint per application id."""
    return re.sub(r"[^A-Za-z0-9_-]", "_", f"{APPLICATION_ID}-{log.scenario}-{log.controller}-seed{log.seed}")


def extras_path(name: str) -> str:
    """Entity of the ``log.extras`` series ``name``."""
    return f"{EXTRAS}/{name}"


class Channel(TypedDict):
    entity: str
    label: str    # legend name with its unit
    group: str    # the panel it goes into
    scale: float  # logged value = scale * RunLog value


PULSE_LABELS = tuple(f"{c} {half} [{u}]" for half in ("1st half", "2nd half")
                     for c, u in (("Fx", "N"), ("Fy", "N"), ("Mz", "N m")))


def disturbance_streams(log: RunLog) -> dict[str, tuple[np.ndarray, tuple[str, ...]]]:
    """Stream -> (values (N, channels), labels with units) of every recorded disturbance: the
    active streams of ``log.disturbances`` and, with a process disturbance, the wrench pulse
    pair realising B_xw w (``process_wrench``, six channels: two halves of Ts)."""
    streams = {name: (np.asarray(values, dtype=np.float64), log.disturbance_labels.get(name, ()))
               for name, values in log.disturbances.items()}
    if "process" in log.disturbances and log.process_wrench is not None:
        streams[PROCESS_WRENCH] = (np.asarray(log.process_wrench, dtype=np.float64).reshape(log.steps, 6),
                                   PULSE_LABELS)
    return streams


def disturbance_channels(log: RunLog) -> list[Channel]:
    """Every channel of every disturbance stream, with its entity, unit and panel: one panel
    per stream and unit family (a stream mixing positions and velocities gets two)."""
    channels = []
    for stream, (values, labels) in disturbance_streams(log).items():
        for i in range(np.shape(values)[1]):
            match = _UNIT.match(labels[i]) if i < len(labels) else None
            name, unit = (match["channel"], match["unit"]) if match else (f"{i}", "")
            shown = _MILLI_UNITS.get(unit, unit)
            group = _UNIT_GROUP.get(shown, "")
            channels.append(Channel(
                entity=f"{DISTURBANCE}/{stream}/{name.replace(' ', '_')}", label=f"{name} [{shown}]" if shown else name,
                group=f"{stream} {group}".strip(), scale=MILLI if shown != unit else 1.0))
    return channels


def extras_groups(names: list[str]) -> dict[str, list[str]]:
    """Extras sharing a prefix before their last ``_`` (``q_y_x``, ``q_y_y``, ``q_y_psi``)
    share a panel; any other gets its own (``prediction_error_std``): one y axis each."""
    prefix = {name: name.rsplit("_", 1)[0] for name in names}
    groups: dict[str, list[str]] = {}
    for name in names:
        shared = sum(p == prefix[name] for p in prefix.values()) > 1
        groups.setdefault(prefix[name] if shared else name, []).append(name)
    return groups


def decimation(steps: int) -> int:
    """Steps per bucket: 1 up to ``MAX_ROWS`` steps, else the bucket giving <= MAX_ROWS rows
    (a bucket keeps two rows: its minimum and its maximum)."""
    return 1 if steps <= MAX_ROWS else math.ceil(2 * steps / MAX_ROWS)


def peak_rows(values: np.ndarray, bucket: int) -> np.ndarray:
    """Row indices keeping the minimum and the maximum of each bucket of ``bucket`` rows, in
    time order (all rows when ``bucket`` is 1); NaN rows are never chosen over numbers."""
    n = values.shape[0]
    if bucket <= 1:
        return np.arange(n)
    padded = np.full(math.ceil(n / bucket) * bucket, np.nan)
    padded[:n] = values
    blocks = padded.reshape(-1, bucket)
    starts = np.arange(blocks.shape[0]) * bucket
    finite = ~np.isnan(blocks)
    low = np.where(finite, blocks, np.inf).argmin(axis=1)
    high = np.where(finite, blocks, -np.inf).argmax(axis=1)
    rows = np.unique(np.concatenate([starts + low, starts + high]))
    return rows[rows < n]


def frame_rows(steps: int) -> np.ndarray:
    """The steps the robot is drawn at: every one, or every n-th beyond ``MAX_ROWS`` (and the last)."""
    stride = max(1, math.ceil(steps / MAX_ROWS))
    rows = np.arange(0, steps, stride)
    return rows if not steps or rows[-1] == steps - 1 else np.append(rows, steps - 1)


def _scalar_columns(log: RunLog) -> dict[str, np.ndarray]:
    """Entity -> the values (N,) logged there, in the units of the panel names."""
    state = np.concatenate([log.y, log.yd], axis=1)
    columns: dict[str, np.ndarray] = {}
    for i, a in enumerate(AXES):
        columns[f"pose/reference/{a}"] = MILLI * log.reference[:, i]
        columns[f"pose/actual/{a}"] = MILLI * log.y[:, i]
        columns[f"pose/measured/{a}"] = MILLI * log.measured[:, i]
        columns[f"velocity/actual/{a}"] = MILLI * state[:, 3 + i]
        columns[f"velocity/measured/{a}"] = MILLI * log.measured[:, 3 + i]
        columns[f"error/{a}"] = MILLI * log.error[:, i]
    for d, u in enumerate(DRIVES):
        columns[f"torque/{u}"] = log.u[:, d]
    columns["loop/violation"] = log.loop_violation
    for name, values in log.extras.items():
        values = np.asarray(values, dtype=np.float64)
        if values.ndim == 1:
            columns[extras_path(name)] = values
        else:
            columns |= {f"{extras_path(name)}/{i}": values[:, i] for i in range(values.shape[1])}
    flat = [column for values, _ in disturbance_streams(log).values() for column in values.T]
    for channel, values in zip(disturbance_channels(log), flat, strict=True):
        columns[channel["entity"]] = channel["scale"] * values
    return columns


def expected_rows(log: RunLog, *, with_links: bool, with_reference_path: bool) -> dict[str, int]:
    """Every entity :func:`write_recording` writes for ``log``, with its number of temporal rows."""
    rows = {META: 0, ROBOT: 0, ZOOM_CENTRE: 0}
    if with_reference_path:
        rows[REFERENCE_PATH] = 0
        rows[ZOOM_REFERENCE] = 0
    if log.steps:
        bucket = decimation(log.steps)
        rows |= {entity: peak_rows(values, bucket).size for entity, values in _scalar_columns(log).items()}
        frames = frame_rows(log.steps).size
        per_frame = [PLATFORM_ACTUAL, PLATFORM_REFERENCE, ERROR_ARROW, ZOOM_FRAME, ZOOM_TRAVELLED]
        if with_links:
            per_frame += [CHAINS, PLATFORM_OUTLINE]
        rows |= dict.fromkeys(per_frame, frames) | {TRAVELLED_PATH: 0}
    if log.marks:
        rows[MARKS] = len(log.marks)
    if log.noise_windows:
        rows[NOISE_WINDOWS] = 2 * len(log.noise_windows)
    return rows


def _check(log: RunLog, link_points: np.ndarray | None, reference_path: np.ndarray | None) -> None:
    """BadInput naming the field whose shape does not fit ``log.steps`` rows."""
    n = log.steps
    shapes = {
        "t": (log.t, (n,)), "reference": (log.reference, (n, 3)), "y": (log.y, (n, 3)),
        "yd": (log.yd, (n, 3)), "measured": (log.measured, (n, 6)),
        "u": (log.u, (n, 4)), "loop_violation": (log.loop_violation, (n,)),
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


def magnification(log: RunLog) -> float:
    """The error vector's magnification in the robot view: the largest of 1, 2, 5, 10, 20, ...
    that draws the largest position error at most 30 mm long (1 for a run without error)."""
    largest = float(np.max(np.hypot(*log.error[:, :2].T), initial=0.0)) if log.steps else 0.0
    if not math.isfinite(largest) or largest <= 0.0:
        return 1.0
    limit = 0.03 / largest
    options = [m * 10.0**e for e in range(7) for m in (1, 2, 5)]
    return max([m for m in options if m <= limit], default=1.0)


def zoom_half_width(log: RunLog) -> float:
    """Half width [mm] of the zoom view: 1.5 times the largest position error, at least 0.5 mm."""
    largest = float(np.nanmax(np.hypot(*log.error[:, :2].T), initial=0.0)) if log.steps else 0.0
    return max(0.5, 1.5 * MILLI * largest) if math.isfinite(largest) else 0.5


class Panel(TypedDict):
    tab: str
    name: str              # the panel's title, with its units and its colours
    series: dict[str, tuple[int, int, int]]  # entity -> colour


def _colour_names(series: Mapping[str, tuple[int, int, int]], labels: Mapping[str, str]) -> str:
    by_colour = {rgb: name for name, rgb in OKABE_ITO.items()}
    return ", ".join(f"{labels[e]} {by_colour[rgb]}" for e, rgb in series.items())


def panels(log: RunLog, columns: Mapping[str, np.ndarray]) -> list[Panel]:
    """Every time-series panel of the blueprint, by tab, with the colour of each series: the
    palette is Okabe-Ito's (reference black, actual vermillion, measured sky blue, the drives
    orange, bluish green, blue, reddish purple). No panel shows a legend (it would cover the
    data): a panel of several series names their colours in its title."""
    role = {"reference": REFERENCE_COLOR, "actual": ACTUAL_COLOR, "measured": MEASURED_COLOR}
    cycle = (*DRIVE_COLORS, OKABE_ITO["vermillion"], OKABE_ITO["sky blue"])
    result: list[Panel] = []

    def add(tab: str, title: str, entities: list[str], colours: list[tuple[int, int, int]] | None = None,
            labels: Mapping[str, str] | None = None) -> None:
        colours = colours or [cycle[i % len(cycle)] for i in range(len(entities))]
        series = dict(zip(entities, colours, strict=True))
        if len(entities) > 1:
            title += ": " + _colour_names(series, labels or {e: e.rsplit("/", 1)[1] for e in entities})
        result.append(Panel(tab=tab, name=title, series=series))

    for a in AXES:
        add("Fig. 3", f"error {a} [{AXIS_UNITS[a]}]", [f"error/{a}"], [ACTUAL_COLOR])
    add("Fig. 3", "torques [N m]", [f"torque/{u}" for u in DRIVES], list(DRIVE_COLORS))
    groups: dict[str, list[Channel]] = {}
    for channel in disturbance_channels(log):
        groups.setdefault(channel["group"], []).append(channel)
    for group, channels in groups.items():
        units = ", ".join(dict.fromkeys(_UNIT.match(c["label"])["unit"] for c in channels if _UNIT.match(c["label"])))
        add("Fig. 3", f"{group} noise" + (f" [{units}]" if units else ""), [c["entity"] for c in channels])
    for a in AXES:
        kinds = ("reference", "actual", "measured")
        add("pose & velocity", f"pose {a} [{AXIS_UNITS[a]}]", [f"pose/{k}/{a}" for k in kinds],
            [role[k] for k in kinds], {f"pose/{k}/{a}": k for k in kinds})
    for a in AXES:
        kinds = ("actual", "measured")
        add("pose & velocity", f"velocity {a} [{RATE_UNITS[a]}]", [f"velocity/{k}/{a}" for k in kinds],
            [role[k] for k in kinds], {f"velocity/{k}/{a}": k for k in kinds})
    add("diagnostics", "loop-closure violation [m]", ["loop/violation"], [OKABE_ITO["blue"]])
    for group, names in extras_groups(list(log.extras)).items():
        entities = [e for n in names for e in columns if e == extras_path(n) or e.startswith(extras_path(n) + "/")]
        add("diagnostics", group, entities, labels={e: e.removeprefix(extras_path(group)).strip("_/") or e
                                                    for e in entities})
    return result


def blueprint(log: RunLog, bounds: rrb.VisualBounds2D | None = None,
              columns: Mapping[str, np.ndarray] | None = None) -> rrb.Blueprint:
    """Robot plane, the zoom on the platform and the run panel on the left; on the right the
    Fig. 3 panels (errors, torques, disturbances), a tab with the pose against its reference
    and one with the diagnostics (extras such as the tuned q_y, each group on its own axis)."""
    columns = _scalar_columns(log) if columns is None else columns
    tabs: dict[str, list[rrb.TimeSeriesView]] = {}
    for panel in panels(log, columns):
        tabs.setdefault(panel["tab"], []).append(rrb.TimeSeriesView(
            name=panel["name"], contents=[f"/{e}" for e in panel["series"]],
            plot_legend=rrb.PlotLegend(visible=False)))
    half = zoom_half_width(log)
    zoom = rrb.Spatial2DView(
        name=f"zoom on the platform [mm]: reference black, actual vermillion (last {ZOOM_TRAIL_S:g} s up to now)",
        origin=f"/{ZOOM}", visual_bounds=rrb.VisualBounds2D(x_range=[-half, half], y_range=[-half, half]),
        time_ranges=rrb.VisibleTimeRange(TIME, start=rrb.TimeRangeBoundary.cursor_relative(seconds=-ZOOM_TRAIL_S),
                                         end=rrb.TimeRangeBoundary.cursor_relative()))
    robot = rrb.Vertical(
        rrb.Spatial2DView(name=f"robot (plane [m], y up); error vector x{magnification(log):g}", origin="/",
                          contents=f"/{ROBOT}/**", visual_bounds=bounds),
        zoom,
        rrb.Tabs(rrb.TextDocumentView(name="run", origin=f"/{META}"), rrb.TextLogView(name="events", origin="/events")),
        row_shares=[3, 2, 2],
    )
    right = rrb.Tabs(*(rrb.Vertical(*views, name=tab) for tab, views in tabs.items()))
    return rrb.Blueprint(rrb.Horizontal(robot, right, column_shares=[2, 3]),
                         rrb.TimePanel(timeline=TIME, state="collapsed"),
                         rrb.BlueprintPanel(state="collapsed"), rrb.SelectionPanel(state="collapsed"))


def _cell(value: object) -> str:
    return str(value).replace("|", "\\|").replace("\n", " ")


def _markdown_table(title: str, rows: Mapping[str, object]) -> str:
    return (f"## {title}\n\n| field | value |\n| --- | --- |\n"
            + "".join(f"| {k} | {_cell(v)} |\n" for k, v in rows.items()))


def metric_rows(metrics: RunMetrics) -> dict[str, str]:
    """The final metrics, in mm / mrad, as the run panel shows them ('n/a' where a metric has
    no steps to average over, e.g. no noise window in the run)."""
    def mm(value: float, unit: str = "mm", factor: float = MILLI) -> str:
        return f"{factor * value:.4g} {unit}" if math.isfinite(value) else "n/a (no steps in that part of the run)"
    m = metrics
    return {
        "rms error x, y, psi": ", ".join(mm(m.rms_error[a], AXIS_UNITS[a]) for a in AXES),
        "max error x, y, psi": ", ".join(mm(m.max_error[a], AXIS_UNITS[a]) for a in AXES),
        "rms position error": mm(m.rms_position_error),
        "rms position error at segment changes": mm(m.transition_rms_position_error),
        "rms torque / max torque": f"{mm(m.rms_torque, 'N m', 1.0)} / {mm(m.max_torque, 'N m', 1.0)}",
        "rms torque rate (all / in bursts / outside)": " / ".join(
            mm(v, "N m/s", 1.0) for v in (m.rms_torque_rate, m.burst_rms_torque_rate, m.quiet_rms_torque_rate)),
        "max loop-closure violation": mm(m.max_loop_violation, "m", 1.0),
    }


def run_document(log: RunLog, settings: Mapping[str, str] | None, metrics: RunMetrics | None,
                 magnified: float) -> str:
    """The run panel (markdown): the run, its settings, its final metrics."""
    rows = {
        "scenario": log.scenario, "controller": log.controller, "seed": log.seed, "status": log.status,
        "Ts [s]": log.Ts, "steps": log.steps, "wall time [s]": f"{log.wall_s:.3f}",
        "marks": ", ".join(f"{t:g} s {label}" for t, label in log.marks) or "-",
        "noise windows": ", ".join(f"{a:g}-{b:g} s" for a, b in log.noise_windows) or "-",
        **{f"simulated robot: {key}": value for key, value in log.robot.items()},
        "robot view": f"error vector drawn x{magnified:g}",
        "decimation": (f"none ({log.steps} <= {MAX_ROWS} steps)" if decimation(log.steps) == 1 else
                       f"series: min and max of every {decimation(log.steps)} steps; robot: every "
                       f"{max(1, math.ceil(log.steps / MAX_ROWS))}th step"),
    }
    text = f"# {log.scenario} / {log.controller} / seed {log.seed}\n\n" + _markdown_table("Run", rows)
    if settings:
        text += "\n" + _markdown_table("Settings", settings)
    if metrics is not None:
        text += "\n" + _markdown_table("Final metrics", metric_rows(metrics))
    return text


def _series_names(log: RunLog) -> dict[str, str]:
    """Legend name of each scalar entity."""
    names = {c["entity"]: c["label"] for c in disturbance_channels(log)}
    for a in AXES:
        for kind in ("reference", "actual", "measured"):
            names[f"pose/{kind}/{a}"] = f"{kind} {a} [{AXIS_UNITS[a]}]"
        for kind in ("actual", "measured"):
            names[f"velocity/{kind}/{a}"] = f"{kind} {a}' [{RATE_UNITS[a]}]"
        names[f"error/{a}"] = f"error {a} [{AXIS_UNITS[a]}]"
    names |= {f"torque/{u}": f"{u} [N m]" for u in DRIVES}
    return names


def _send_scalars(rec: rr.RecordingStream, log: RunLog, columns: Mapping[str, np.ndarray]) -> None:
    """Every scalar series, decimated beyond MAX_ROWS steps, with its legend name and colour."""
    bucket = decimation(log.steps)
    names = _series_names(log)
    colours = {entity: rgb for panel in panels(log, columns) for entity, rgb in panel["series"].items()}
    for entity, values in columns.items():
        rows = peak_rows(values, bucket)
        width = 1.0 if "/measured/" in entity else 1.5
        rec.log(entity, rr.SeriesLines(names=[names.get(entity, entity.removeprefix(f"{EXTRAS}/"))],
                                       colors=[colours[entity]], widths=[width]), static=True)
        index = [rr.TimeColumn(TIME, duration=log.t[rows]), rr.TimeColumn(STEP, sequence=rows)]
        rec.send_columns(entity, indexes=index, columns=rr.Scalars.columns(scalars=values[rows]))


def _send_events(rec: rr.RecordingStream, path: str, times: list[float], texts: list[str], level: str,
                 Ts: float) -> None:
    if not times:
        return
    index = [rr.TimeColumn(TIME, duration=times),
             rr.TimeColumn(STEP, sequence=np.rint(np.asarray(times) / Ts).astype(np.int64))]
    rec.send_columns(path, indexes=index, columns=rr.TextLog.columns(text=texts, level=[level] * len(texts)))


def _send_robot(rec: rr.RecordingStream, log: RunLog, link_points: np.ndarray | None, magnified: float) -> None:
    rows = frame_rows(log.steps)
    index = [rr.TimeColumn(TIME, duration=log.t[rows]), rr.TimeColumn(STEP, sequence=rows)]
    actual, reference = log.y[rows, :2], log.reference[rows, :2]
    rec.send_columns(PLATFORM_ACTUAL, indexes=index, columns=rr.Points2D.columns(positions=actual))
    rec.log(PLATFORM_ACTUAL, rr.Points2D.from_fields(colors=[ACTUAL_COLOR], radii=_points(4.0)), static=True)
    rec.send_columns(PLATFORM_REFERENCE, indexes=index, columns=rr.Points2D.columns(positions=reference))
    rec.log(PLATFORM_REFERENCE, rr.Points2D.from_fields(colors=[REFERENCE_COLOR], radii=_points(3.0)), static=True)
    rec.send_columns(ERROR_ARROW, indexes=index,
                     columns=rr.Arrows2D.columns(origins=reference, vectors=magnified * (actual - reference)))
    rec.log(ERROR_ARROW, rr.Arrows2D.from_fields(colors=[ACTUAL_COLOR], labels=[f"error x{magnified:g}"],
                                                 show_labels=[True], radii=_points(1.5)), static=True)
    rec.log(TRAVELLED_PATH, rr.LineStrips2D([log.y[:, :2]], colors=[ACTUAL_COLOR], radii=_THIN), static=True)
    # zoom: the frame moves so that the reference point sits at the view's centre, in mm
    rec.send_columns(ZOOM_FRAME, indexes=index, columns=rr.Transform3D.columns(
        translation=np.column_stack([-MILLI * reference[:, 0], MILLI * reference[:, 1], np.zeros(rows.size)]),
        scale=np.tile([MILLI, -MILLI, 1.0], (rows.size, 1))))
    previous = log.y[np.concatenate([rows[:1], rows[:-1]]), :2]  # the frame drawn before
    segments = np.stack([previous, actual], axis=1)
    rec.send_columns(ZOOM_TRAVELLED, indexes=index, columns=rr.LineStrips2D.columns(strips=segments))
    rec.log(ZOOM_TRAVELLED, rr.LineStrips2D.from_fields(colors=[ACTUAL_COLOR], radii=_points(1.2), draw_order=1.0),
            static=True)
    if link_points is None:
        return
    links = link_points[rows]
    n = rows.size
    strips = rr.LineStrips2D.columns(strips=links.reshape(n * 4, 3, 2)).partition(np.full(n, 4))
    rec.send_columns(CHAINS, indexes=index, columns=strips)
    rec.log(CHAINS, rr.LineStrips2D.from_fields(colors=[(120, 120, 120)], radii=_points(2.5)), static=True)
    pins = links[:, :, 2, :]
    outline = np.concatenate([pins, pins[:, :1]], axis=1)  # (n, 5, 2): closed through the 4 pins
    rec.send_columns(PLATFORM_OUTLINE, indexes=index, columns=rr.LineStrips2D.columns(strips=outline))
    rec.log(PLATFORM_OUTLINE, rr.LineStrips2D.from_fields(colors=[(60, 60, 60)], radii=_points(2.5)), static=True)


def write_recording(
    path: Path,
    log: RunLog,
    link_points: np.ndarray | None,
    reference_path: np.ndarray | None,
    *,
    settings: Mapping[str, str] | None = None,
    metrics: RunMetrics | None = None,
) -> Path:
    """Write ``log`` to the ``.rrd`` file ``path`` through a recording stream of its own; the
    file is complete (footer written) on return. ``settings`` (label -> value, e.g.
    :func:`scenarios.output.run_settings.run_settings`) and the final ``metrics`` go into the
    run panel. Raises BadInput on inconsistent shapes and OSError if the file cannot be
    written (disk full): it is written beside ``path`` and renamed when whole, so ``path``
    never holds a truncated recording.

    Examples
    --------
    >>> import tempfile
    >>> from robot import MovingSlide
    >>> from scenarios.definition.disturbances import Disturbances, WhiteStream
    >>> from scenarios.definition.reference import scenario_reference
    >>> from scenarios.definition.settings import Scenario
    >>> from scenarios.definition.trajectory import STrajectory
    >>> from scenarios.evaluation.metrics import run_metrics
    >>> from scenarios.output.run_settings import run_settings
    >>> from scenarios.simulation.build import build_controller
    >>> from scenarios.simulation.loop import simulate
    >>> short = Scenario(name="short", trajectory=STrajectory(rest=0.1, motion=1.0, ramp=0.25),
    ...                  disturbance=Disturbances(measurement=WhiteStream(std=5e-5, windows=((0.5, 0.7),))))
    >>> slide, reference = MovingSlide(short.robot.parameters), scenario_reference(short)
    >>> log = simulate(short, build_controller("mpc", short, slide), 1, slide, reference)
    >>> path = write_recording(Path(tempfile.mkdtemp()) / "short.rrd", log, None, reference.path,
    ...                        settings=run_settings(short, "mpc", 1), metrics=run_metrics(log))
    >>> summary = read_recording_summary(path)
    >>> summary["complete"], summary["has_blueprint"], summary["rows"]["error/x"] == log.steps
    (True, True, True)
    """
    _check(log, link_points, reference_path)
    path = Path(path)
    path.parent.mkdir(parents=True, exist_ok=True)
    return write_atomically(path, lambda partial: _write_stream(partial, path, log, link_points,
                                                               reference_path, settings, metrics))


def _write_stream(partial: Path, path: Path, log: RunLog, link_points: np.ndarray | None,
                  reference_path: np.ndarray | None, settings: Mapping[str, str] | None,
                  metrics: RunMetrics | None) -> None:
    rec = rr.RecordingStream(application_id(log), recording_id=uuid.uuid4())
    rec.save(partial)
    magnified = magnification(log)
    columns = _scalar_columns(log) if log.steps else {}
    try:
        rec.send_blueprint(blueprint(log, robot_bounds(link_points), columns), make_active=True, make_default=True)
        rec.send_recording_name(f"{log.scenario} / {log.controller} / seed {log.seed}")
        rec.log(META, rr.TextDocument(run_document(log, settings, metrics, magnified),
                                      media_type=rr.MediaType.MARKDOWN), static=True)
        rec.log(ROBOT, rr.Transform3D(scale=[1.0, -1.0, 1.0]), static=True)
        rec.log(ZOOM_CENTRE, rr.Points2D([[0.0, 0.0]], colors=[REFERENCE_COLOR], radii=_points(5.0),
                                         labels=["reference now"]), static=True)
        if reference_path is not None:
            rec.log(REFERENCE_PATH, rr.LineStrips2D([reference_path], colors=[REFERENCE_COLOR], radii=_THIN),
                    static=True)
            rec.log(ZOOM_REFERENCE, rr.LineStrips2D([reference_path], colors=[REFERENCE_COLOR],  # wider, drawn under
                                                    radii=_points(3.0), draw_order=0.0), static=True)
        if log.steps:
            _send_scalars(rec, log, columns)
            _send_robot(rec, log, link_points, magnified)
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
    recording = reader.recordings()[0]
    return RecordingSummary(
        rows=rows, static=sorted(static), has_blueprint=has_blueprint, complete=complete,
        recording_id=recording.recording_id, application_id=recording.application_id,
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


def read_panel_names(path: Path) -> list[str]:
    """The names of every view (panel) of the blueprint embedded in ``path``."""
    reader = RrdReader(path)
    names: list[str] = []
    for store in reader.blueprints():
        for chunk in reader.stream(store=store):
            batch = chunk.to_record_batch()
            if "ViewBlueprint:display_name" in batch.schema.names:
                names += [n for row in batch.column("ViewBlueprint:display_name").to_pylist() for n in row or ()]
    return names
