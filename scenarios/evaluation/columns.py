"""A run's metrics as flat table columns whose names carry their SI unit, and back.

``rms_error = {"x": ..., "psi": ...}`` becomes ``rms_error_x_m`` and ``rms_error_psi_rad``;
``rms_torque`` becomes ``rms_torque_Nm``. Every field of :class:`RunMetrics` has a unit here
(a test checks it), so a metric added later cannot reach a results table unlabelled.

Examples
--------
>>> from scenarios.evaluation.columns import metric_columns
>>> "rms_error_psi_rad" in metric_columns()
True
"""

from __future__ import annotations

import dataclasses
import re
import typing
from typing import Any

from scenarios.evaluation.metrics import AXES, RunMetrics

AXIS_UNITS = {"x": "m", "y": "m", "psi": "rad"}
# unit of each scalar field ("" for a count or a label); dict fields take AXIS_UNITS
UNITS: dict[str, str] = {
    "steps": "",
    "status": "",
    "rms_position_error": "m",
    "transition_rms_position_error": "m",
    "rms_torque": "Nm",
    "max_torque": "Nm",
    "rms_torque_rate": "Nm_per_s",
    "burst_rms_torque_rate": "Nm_per_s",
    "quiet_rms_torque_rate": "Nm_per_s",
    "max_loop_violation": "m",
    "max_position_error": "m",
    "burst_oscillation": "Nm",
    "quiet_oscillation": "Nm",
    "wall_s": "",  # already named with its unit
    "max_abs_torque": "Nm",
    "saturated_fraction": "",     # a share of the steps
    "saturation_bursts": "",      # a count
    "longest_saturation_s": "",   # already named with its unit
}
# nested dataclass fields: one column per sub-field, named <field>_<sub-field>_<unit>
NESTED_UNITS: dict[str, dict[str, str]] = {
    "transients": {"excess": "m", "steady": "m", "kept": "", "excluded": ""},
    "split": {"lag_rms_position": "m", "lag_rms_angle": "rad", "disturbance_rms_position": "m",
              "disturbance_rms_angle": "rad", "disturbance_rms_torque": "Nm",
              "disturbance_rms_torque_rate": "Nm_per_s", "burst_disturbance_rms_position": "m",
              "attenuation_ratio": "", "ratio_stream": "", "disturbance_rms": ""},
}


def _is_per_axis(hint: Any) -> bool:
    return typing.get_origin(hint) is dict


def _hints() -> dict[str, Any]:
    return typing.get_type_hints(RunMetrics)


def _name(field: str, unit: str) -> str:
    return f"{field}_{unit}" if unit else field


def unlabelled_fields() -> list[str]:
    """Fields of RunMetrics that have no unit here (must be empty)."""
    hints = _hints()
    missing = [f.name for f in dataclasses.fields(RunMetrics)
               if not _is_per_axis(hints[f.name]) and f.name not in UNITS and f.name not in NESTED_UNITS]
    for name, units in NESTED_UNITS.items():
        missing += [f"{name}.{f.name}" for f in dataclasses.fields(hints[name]) if f.name not in units]
    return missing


def metric_columns() -> list[str]:
    """Every column :func:`flatten` produces, in field order."""
    hints, names = _hints(), []
    for f in dataclasses.fields(RunMetrics):
        if _is_per_axis(hints[f.name]):
            names += [_name(f"{f.name}_{axis}", AXIS_UNITS[axis]) for axis in AXES]
        elif f.name in NESTED_UNITS:
            names += [_name(f"{f.name}_{sub}", unit) for sub, unit in NESTED_UNITS[f.name].items()]
        else:
            names.append(_name(f.name, UNITS[f.name]))
    return names


def flatten(metrics: RunMetrics) -> dict[str, Any]:
    """The metrics as ``{column: value}``."""
    hints, row = _hints(), {}
    for f in dataclasses.fields(RunMetrics):
        value = getattr(metrics, f.name)
        if _is_per_axis(hints[f.name]):
            for axis in AXES:
                row[_name(f"{f.name}_{axis}", AXIS_UNITS[axis])] = value[axis]
        elif f.name in NESTED_UNITS:
            for sub, unit in NESTED_UNITS[f.name].items():
                row[_name(f"{f.name}_{sub}", unit)] = getattr(value, sub)
        else:
            row[_name(f.name, UNITS[f.name])] = value
    return row


def unflatten(row: dict[str, Any]) -> RunMetrics:
    """The :class:`RunMetrics` a row of :func:`flatten` came from."""
    hints, values = _hints(), {}
    for f in dataclasses.fields(RunMetrics):
        if _is_per_axis(hints[f.name]):
            values[f.name] = {axis: row[_name(f"{f.name}_{axis}", AXIS_UNITS[axis])] for axis in AXES}
        elif f.name in NESTED_UNITS:
            values[f.name] = hints[f.name](**{sub: row[_name(f"{f.name}_{sub}", unit)]
                                              for sub, unit in NESTED_UNITS[f.name].items()})
        else:
            values[f.name] = row[_name(f.name, UNITS[f.name])]
    return RunMetrics(**values)


def claim_id(claim: dict[str, Any]) -> str:
    """A claim's stable id: its ``id`` field, or a slug of its text."""
    if claim.get("id"):
        return str(claim["id"])
    return re.sub(r"[^a-z0-9]+", "_", str(claim["claim"]).lower()).strip("_")[:60]
