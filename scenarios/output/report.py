"""What ``run`` and ``compare`` print: a JSON document or a readable table."""

from __future__ import annotations

import math

from scenarios.evaluation.metrics import AXES
from scenarios.evaluation.outcome import RunOutcome


def finite_or_none(value: object) -> object:
    """The value with every nan / inf replaced by None (JSON has no nan), recursively."""
    if isinstance(value, float):
        return value if math.isfinite(value) else None
    if isinstance(value, dict):
        return {key: finite_or_none(v) for key, v in value.items()}
    if isinstance(value, (list, tuple)):
        return [finite_or_none(v) for v in value]
    return value


def outcome_json(outcome: RunOutcome) -> dict:
    """One controller's entry of the JSON output."""
    m = outcome.metrics.as_dict()
    return finite_or_none({**m, "recording": outcome.recording, "simulated_robot": outcome.log.robot})


def comparison_json(scenario: str, seed: int, outcomes: dict[str, RunOutcome],
                    claims: list[dict]) -> dict:
    return {"scenario": scenario, "seed": seed,
            "controllers": {name: outcome_json(o) for name, o in outcomes.items()},
            "claims": finite_or_none(claims)}


HEADER = ("controller", "rms x", "rms y", "rms psi", "max |e_xy|", "transient", "lag xy",
          "dist xy", "dist psi", "dist u", "z/w", "rms u", "rms du/dt", "wall", "status")
UNITS = ("", "[mm]", "[mm]", "[mrad]", "[mm]", "[mm]", "[mm]", "[mm]", "[mrad]", "[N m]", "",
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
    units = (*UNITS[:-2], *(SATURATION_UNITS if saturating else ()), *UNITS[-2:])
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
