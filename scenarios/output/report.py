"""What ``run`` and ``compare`` print: a JSON document or a readable table."""

from __future__ import annotations

from scenarios.evaluation.outcome import RunOutcome
from scenarios.evaluation.metrics import AXES


def outcome_json(outcome: RunOutcome) -> dict:
    """One controller's entry of the JSON output."""
    m = outcome.metrics.as_dict()
    return {**m, "recording": outcome.recording}


def comparison_json(scenario: str, seed: int, outcomes: dict[str, RunOutcome],
                    claims: list[dict]) -> dict:
    return {"scenario": scenario, "seed": seed,
            "controllers": {name: outcome_json(o) for name, o in outcomes.items()},
            "claims": claims}


HEADER = ("controller", "rms x", "rms y", "rms psi", "max |e_xy|", "at changes", "rms u",
          "rms du/dt", "wall", "status")
UNITS = ("", "[mm]", "[mm]", "[mrad]", "[mm]", "[mm]", "[N m]", "[N m/s]", "[s]", "")


def _row(name: str, outcome: RunOutcome) -> tuple[str, ...]:
    m = outcome.metrics
    max_xy = max(m.max_error["x"], m.max_error["y"])
    return (name, *(f"{m.rms_error[a] * 1e3:.4f}" for a in AXES), f"{max_xy * 1e3:.4f}",
            f"{m.transition_rms_position_error * 1e3:.4f}", f"{m.rms_torque:.4f}",
            f"{m.rms_torque_rate:.3f}", f"{m.wall_s:.2f}", m.status)


def table(outcomes: dict[str, RunOutcome]) -> str:
    rows = [HEADER, UNITS] + [_row(name, o) for name, o in outcomes.items()]
    widths = [max(len(row[i]) for row in rows) for i in range(len(HEADER) - 1)]
    lines = []
    for row in rows:
        cells = [row[0].ljust(widths[0])] + [c.rjust(w) for c, w in zip(row[1:-1], widths[1:])]
        lines.append("  ".join(cells + [row[-1]]).rstrip())
    return "\n".join(lines)


def claims_text(claims: list[dict]) -> str:
    return "\n".join(f"[{'holds' if c['holds'] else 'FAILS'}] {c['claim']}\n        {c['evidence']}"
                     for c in claims)
