"""The robustness command's tables, summary and figure from given boundaries and sweeps (the
computations themselves are tests/scenarios/running/test_robustness.py's)."""

from __future__ import annotations

import numpy as np
import pytest

from scenarios.cli.commands.robustness import (
    boundaries_table,
    predictive_table,
    summary,
    summary_table,
)
from scenarios.running.robustness import Boundary, PredictivePoint

BOUNDARIES = [
    Boundary("best", "h2", "platform", 0.1, 0.959, {0.979: "completed", 0.939: "diverged at t = 2.14 s: x"}),
    Boundary("best", "h2", "platform", 5.0, None, {5.0: "completed"}),
    Boundary("best", "hinf", "platform", 0.1, 0.892, {0.912: "completed", 0.872: "completed",
                                                    0.852: "diverged at t = 3.64 s: x"}),
]
POINTS = [PredictivePoint("best", "mpc", "sdc", r, s, 1e-4, 0.1, 0.5)
          for r, s in ((0.2, "diverged at t = 0.3 s: x"), (0.6, "completed"), (1.0, "completed"), (5.0, "completed"))]


def test_tables_and_summary_state_boundaries_and_disagreements():
    text = boundaries_table(BOUNDARIES, 2.583)
    assert "0.959" in text and "-0.106" in text and "agrees" in text
    assert "DISAGREES (MuJoCo diverges at 0.852)" in text
    assert "diverged at t = 0.3 s\n" in predictive_table(POINTS) and "0.1000" in predictive_table(POINTS)
    rows = summary(BOUNDARIES, POINTS)
    h2, hinf, mpc = rows
    assert h2["platform"] == [0.959, 5.0] and h2["by"] == "prediction, MuJoCo-confirmed"
    assert hinf["by"] == "prediction; MuJoCo diverges only at 0.852"
    assert mpc["controller"] == "mpc (sdc)" and mpc["platform"] == [0.6, 5.0]
    assert "0.959 .. 5" in summary_table(rows)


def test_figure_is_drawn(tmp_path):
    pytest.importorskip("matplotlib")
    from scenarios.output.robustness_figure import draw_robustness
    values = np.geomspace(0.1, 5.0, 5)
    curves = [("best", key, values, {"h2": 1.0 / values, "hinf": 0.9 / values}) for key in ("platform", "mass_scale")]
    markers = [("best", "platform", "h2", 0.979, True), ("best", "platform", "h2", 0.939, False)]
    sweeps = [("best", "mpc", "sdc", np.array([0.2, 1.0]), np.array([1e-4, 1e-4]), np.array([0.1, 0.1]),
               np.array([False, True]))]
    draw_robustness(tmp_path / "r.png", curves, markers, sweeps)
    assert (tmp_path / "r.png").stat().st_size > 10_000
