"""Runs made to diverge stop with a clear status and exit code 3, and their ``.rrd`` is valid
and readable up to the stop: one row per completed step, blueprint embedded, footer written."""

from __future__ import annotations

import json
from dataclasses import dataclass
from pathlib import Path

import numpy as np
import pytest

import scenarios.running.experiment
from scenarios.cli.main import main
from scenarios.output.recording import META, SCALAR_SERIES, read_recording_summary, read_scalar_series


class Sabotaged:
    """Test-local controller: the scenario's own law with its torques scaled by ``scale``
    (gains scaled up) and NaN torques from step ``nan_at`` on."""

    def __init__(self, inner, scale: float, nan_at: int | None) -> None:
        self.inner, self.scale, self.nan_at = inner, scale, nan_at
        self.name, self.horizon, self.k = inner.name, inner.horizon, 0

    def reset(self) -> None:
        self.inner.reset()
        self.k = 0

    def diagnostics(self) -> dict[str, float]:
        return self.inner.diagnostics()

    def step(self, x: np.ndarray, r: np.ndarray) -> np.ndarray:
        u = self.scale * self.inner.step(x, r)
        self.k += 1
        return u if self.nan_at is None or self.k <= self.nan_at else np.full(4, np.nan)


@dataclass(frozen=True)
class Divergence:
    id: str
    toml: str
    controller: str
    status: str          # the run's status, exactly
    steps: int           # rows recorded
    scale: float = 1.0
    nan_at: int | None = None


CASES = (
    Divergence("hinf-tiny-Qu", "[controllers.hinf]\nQu = 1e-7\n", "hinf",
               "diverged at t = 0.27 s: torque 51.5 N m exceeds limits.max_torque = 50 N m", 28),
    Divergence("gains-doubled", "[limits]\nmax_torque = 1e6\n", "h2",
               "diverged at t = 0.13 s: angle error 0.302 rad exceeds limits.max_angle_error = 0.2 rad",
               14, scale=2.0),
    Divergence("position-limit-tightened", "[limits]\nmax_position_error = 5e-4\n", "mpc",
               "diverged at t = 0.92 s: position error 0.000518 m exceeds limits.max_position_error "
               "= 0.0005 m", 93),
    Divergence("mujoco-unstable", "[limits]\nmax_torque = 1e9\nmax_position_error = 10.0\n"
               "max_angle_error = 100.0\n", "h2",
               "diverged at t = 0.01 s: non-finite state", 1, scale=1e6),  # not reset to qpos0
    Divergence("nan-torque", "", "anisotropic",
               "diverged at t = 0.40 s: non-finite state or torque", 40, nan_at=40),
    Divergence("nan-first-torque", "", "h2",
               "diverged at t = 0.00 s: non-finite state or torque", 0, nan_at=0),
)


@pytest.mark.parametrize("case", CASES, ids=[c.id for c in CASES])
def test_diverged_run_stops_with_exit_3_and_a_readable_recording(
        case: Divergence, tmp_path: Path, capsys: pytest.CaptureFixture[str],
        monkeypatch: pytest.MonkeyPatch) -> None:
    real = scenarios.running.experiment.build_controller
    if case.scale != 1.0 or case.nan_at is not None:
        monkeypatch.setattr(scenarios.running.experiment, "build_controller",
                            lambda *args: Sabotaged(real(*args), case.scale, case.nan_at))
    toml, out = tmp_path / f"{case.id}.toml", tmp_path / f"{case.id}.rrd"
    toml.write_text(case.toml)
    code = main(["run", str(toml), "--controller", case.controller, "--out", str(out), "--json"])
    captured = capsys.readouterr()
    assert code == 3
    assert "Traceback" not in captured.err
    *warnings, last = captured.err.strip().splitlines()
    assert last == f"{case.controller}: {case.status}; recording {out}"
    assert all(line.startswith("MuJoCo: ") for line in warnings)  # its own, on stderr, not stdout
    data = json.loads(captured.out)
    status = data["status"]
    assert status["code"] == "diverged" and data["steps"] == case.steps
    assert case.status == f"diverged at t = {status['t']:.2f} s: {status['reason']}"

    summary = read_recording_summary(out)
    assert summary["complete"] and summary["has_blueprint"]
    assert META in summary["static"]
    if case.steps == 0:
        assert not set(SCALAR_SERIES) & set(summary["rows"])
        return
    for entity in SCALAR_SERIES:
        assert summary["rows"][entity] == case.steps, entity
    t, torque = read_scalar_series(out, "torque/u1")
    assert t.size == case.steps and abs(t[-1] - (case.steps - 1) * 0.01) < 1e-8
    assert np.isfinite(torque).all()
    if "limits.max_torque" in case.status:  # the step that broke the limit is kept: its torque is recorded
        u = np.column_stack([read_scalar_series(out, f"torque/u{i}")[1] for i in range(1, 5)])
        assert np.abs(u[-1]).max() == pytest.approx(data["max_torque"]) and data["max_torque"] > 50.0
