"""What ``run`` and ``compare`` print: a JSON document or a readable table.

The JSON of a run records its settings whole (``resolved_scenario``: every field of the
Scenario after defaults, :func:`scenario_from_json` rebuilds it), the ``units`` of every
metric, and a structured ``status``; it is strict JSON (:mod:`scenarios.output.strict_json`).
"""

from __future__ import annotations

import dataclasses
import math
import re

from moving_slide.errors import BadInput
from scenarios.definition.settings import Scenario, scenario_from_dict
from scenarios.definition.trajectory import CsvTrajectory, Trajectory
from scenarios.evaluation.metrics import AXES, TRANSITION_HALF_WIDTH_S
from scenarios.evaluation.outcome import RunOutcome
from scenarios.output.strict_json import finite
from scenarios.simulation.runlog import RunLog

_PER_AXIS = {"x": "m", "y": "m", "psi": "rad"}
UNITS = {
    "rms_error": _PER_AXIS, "max_error": _PER_AXIS, "rms_position_error": "m",
    "transition_rms_position_error": "m", "rms_torque": "N m", "max_torque": "N m",
    "rms_torque_rate": "N m/s", "burst_rms_torque_rate": "N m/s", "quiet_rms_torque_rate": "N m/s",
    "max_loop_violation": "m", "wall_s": "s", "steps": "1", "status.t": "s",
    "max_abs_torque": "N m", "saturated_fraction": "1", "saturation_bursts": "1",
    "longest_saturation_s": "s", "max_position_error": "m",
    "transients": {"excess": "m", "steady": "m", "kept": "1", "excluded": "1"},
    "burst_oscillation": "N m", "quiet_oscillation": "N m",
    "split": {"lag_rms_position": "m", "lag_rms_angle": "rad", "disturbance_rms_position": "m",
              "disturbance_rms_angle": "rad", "disturbance_rms_torque": "N m",
              "disturbance_rms_torque_rate": "N m/s", "burst_disturbance_rms_position": "m",
              "attenuation_ratio": "units of z_d per unit of the stream ratio_stream",
              "disturbance_rms": "the units of the stream ratio_stream"},
}
NULL_REASONS = {  # why a metric has no value (an RMS over no steps)
    "transition_rms_position_error": f"no step within {TRANSITION_HALF_WIDTH_S:g} s of a segment change",
    "burst_rms_torque_rate": "no step inside a noise window",
    "quiet_rms_torque_rate": "no step outside the noise windows",
    **dict.fromkeys(("rms_error", "x", "y", "psi", "rms_position_error", "rms_torque",
                     "rms_torque_rate"), "the run has no steps"),
    "burst_oscillation": "no step inside a noise window",
    "quiet_oscillation": "no step outside the noise windows",
    **dict.fromkeys(("excess", "steady"), "no segment change kept (none in the run, or each overlaps a burst)"),
    **dict.fromkeys(("lag_rms_position", "lag_rms_angle", "disturbance_rms_position", "disturbance_rms_angle",
                     "disturbance_rms_torque", "disturbance_rms_torque_rate", "burst_disturbance_rms_position",
                     "attenuation_ratio", "disturbance_rms"),
                    "no error split: no noise-free twin (--no-twin, no disturbance on, or the caller's "
                    "own controller)"),
}
_DIVERGED = re.compile(r"^diverged at t = (?P<t>[-+0-9.eE]+) s: (?P<reason>.*)$", re.DOTALL)


def run_status(log: RunLog) -> dict:
    """``{"code": "completed" | "diverged" | "interrupted", "t": [s], "reason": str | None}``:
    ``t`` is where the run stopped (the end of its last step when completed)."""
    reached = float(log.t[-1]) + log.Ts if log.steps else 0.0
    if log.status == "completed":
        return {"code": "completed", "t": reached, "reason": None}
    if log.status == "interrupted":
        return {"code": "interrupted", "t": reached, "reason": "interrupted by the user (Ctrl-C)"}
    match = _DIVERGED.match(log.status)
    if match:
        return {"code": "diverged", "t": float(match["t"]), "reason": match["reason"]}
    return {"code": "diverged", "t": reached, "reason": log.status.removeprefix("diverged: ")}


def _table(settings: object) -> dict:
    """A settings dataclass as its scenario-file table: the fields a file may write (not those
    set from elsewhere, marked ``from``, such as a section's ``Ts``), nested tables alike."""
    table = {}
    for f in dataclasses.fields(settings):
        if not f.init or "from" in f.metadata:
            continue
        value = getattr(settings, f.name)
        table[f.name] = _table(value) if dataclasses.is_dataclass(value) else value
    return table


def _trajectory_table(trajectory: Trajectory) -> dict:
    """``[trajectory]`` as a file writes it: its ``kind`` and fields (a CSV path with its
    samples and their lines in the file: the JSON stands alone, without the file)."""
    return {"kind": trajectory.kind, **_table(trajectory)}


def scenario_json(scenario: Scenario) -> dict:
    """Every field of ``scenario`` after defaults, as a scenario file writes it: what a run
    needs to be made again. A field that is infinite or None (``torque_limit``: no limit,
    ``encoder_resolution``: exact) is left out, as a scenario file leaves it out: neither JSON
    nor TOML has them, and the default it falls back to is that value."""
    def finite_only(table: dict) -> dict:
        return {key: finite_only(value) if isinstance(value, dict) else value for key, value in table.items()
                if value is not None and not (isinstance(value, float) and math.isinf(value))}
    return finite_only({**_table(scenario), "trajectory": _trajectory_table(scenario.trajectory)})


def scenario_from_json(document: dict) -> Scenario:
    """The Scenario of a ``resolved_scenario`` block (checked as a scenario file is; a CSV
    path from the samples the block holds, not from its file)."""
    trajectory = document.get("trajectory")
    if isinstance(trajectory, dict) and trajectory.get("kind") == "csv" and "samples" in trajectory:
        fields = {key: value for key, value in trajectory.items() if key != "kind"}
        try:
            path = CsvTrajectory(**{**fields, "samples": tuple(map(tuple, fields["samples"])),
                                    "lines": tuple(fields.get("lines", ()))})
        except (TypeError, ValueError) as error:
            raise BadInput(f"resolved_scenario: trajectory: {error}") from None
        document = {**document, "trajectory": path}
    return scenario_from_dict(document, "resolved_scenario")


def finite_or_none(value: object) -> object:
    """The value with every nan / inf replaced by None (JSON has no nan), recursively (the
    reasons aside: :func:`scenarios.output.strict_json.dumps` keeps them)."""
    return finite(value)[0]


def outcome_json(outcome: RunOutcome) -> dict:
    """One controller's entry of the JSON output."""
    m = outcome.metrics.as_dict()
    return {**m, "status": run_status(outcome.log), "recording": outcome.recording,
            "simulated_robot": outcome.log.robot}


def run_json(scenario: Scenario, seed: int, outcome: RunOutcome) -> dict:
    """The JSON document of ``run``."""
    return {"scenario": scenario.name, "seed": seed, "controller": outcome.controller,
            **outcome_json(outcome), "units": UNITS, "resolved_scenario": scenario_json(scenario)}


def comparison_json(scenario: Scenario, seed: int, outcomes: dict[str, RunOutcome],
                    claims: list[dict]) -> dict:
    """The JSON document of ``compare``."""
    return {"scenario": scenario.name, "seed": seed,
            "controllers": {name: outcome_json(o) for name, o in outcomes.items()},
            "claims": claims, "units": UNITS, "resolved_scenario": scenario_json(scenario)}


HEADER = ("controller", "rms x", "rms y", "rms psi", "max |e_xy|", "transient", "lag xy",
          "dist xy", "dist psi", "dist u", "z/w", "rms u", "rms du/dt", "wall", "status")
TABLE_UNITS = ("", "[mm]", "[mm]", "[mrad]", "[mm]", "[mm]", "[mm]", "[mm]", "[mrad]", "[N m]", "",
               "[N m]", "[N m/s]", "[s]", "")


SATURATION_HEADER = ("max |u|", "saturated", "longest")
SATURATION_UNITS = ("[N m]", "[%]", "[s]")


def _row(name: str, outcome: RunOutcome, saturating: bool) -> tuple[str, ...]:
    m, s = outcome.metrics, outcome.metrics.split
    drives = (f"{m.max_abs_torque:.4f}", f"{m.saturated_fraction * 100:.1f}",
              f"{m.longest_saturation_s:.2f}") if saturating else ()
    return (name, *(f"{m.rms_error[a] * 1e3:.4f}" for a in AXES), f"{m.max_position_error * 1e3:.4f}",
            f"{m.transients.excess * 1e3:.4f}", f"{s.lag_rms_position * 1e3:.4f}",
            f"{s.disturbance_rms_position * 1e3:.4f}", f"{s.disturbance_rms_angle * 1e3:.4f}",
            f"{s.disturbance_rms_torque:.4f}", f"{s.attenuation_ratio:.4f}",
            f"{m.rms_torque:.4f}", f"{m.rms_torque_rate:.3f}", *drives, f"{m.wall_s:.2f}", m.status)


def table(outcomes: dict[str, RunOutcome]) -> str:
    """Columns: errors; 'transient' at segment changes minus the steady lag (metrics.Transients);
    the split: 'lag xy' (noise-free twin), 'dist xy', 'dist psi', 'dist u' (run minus twin) and
    'z/w' (attenuation ratio RMS z_d / RMS w), 'nan' where the twin is off; with a torque limit
    also the largest applied torque, the share of steps saturated and the longest saturated
    stretch."""
    saturating = any(o.log.robot.get("torque_limit") is not None for o in outcomes.values())
    extra = SATURATION_HEADER if saturating else ()
    header = (*HEADER[:-2], *extra, *HEADER[-2:])
    units = (*TABLE_UNITS[:-2], *(SATURATION_UNITS if saturating else ()), *TABLE_UNITS[-2:])
    rows = [header, units] + [_row(name, o, saturating) for name, o in outcomes.items()]
    widths = [max(len(row[i]) for row in rows) for i in range(len(header) - 1)]
    lines = []
    for row in rows:
        cells = [row[0].ljust(widths[0])] + [c.rjust(w) for c, w in zip(row[1:-1], widths[1:])]
        lines.append("  ".join(cells + [row[-1]]).rstrip())
    return "\n".join(lines)


def claims_text(claims: list[dict]) -> str:
    verdict = {True: "holds", False: "FAILS", None: "n/a  "}
    return "\n".join(f"[{verdict[c['holds']]}] {c['claim']} ({c['id']})\n        {c['evidence']}"
                     for c in claims)
