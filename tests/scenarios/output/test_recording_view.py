"""What the recording shows: units, colours, the zoom and the magnified error, the run
panel, one blueprint per recording, and the decimation of long runs."""

from __future__ import annotations

import dataclasses
from pathlib import Path

import numpy as np
import pytest
from benchmark_modules import load
from rerun.chunk import RrdReader

from scenarios.definition.settings import load_scenario
from scenarios.evaluation.metrics import run_metrics
from scenarios.output import recording
from scenarios.output.recording import (
    DRIVE_COLORS,
    OKABE_ITO,
    magnification,
    panels,
    peak_rows,
    read_panel_names,
    read_recording_summary,
    read_scalar_series,
    write_recording,
)
from scenarios.output.run_settings import run_settings

benchmark = load("recording")


def static_column(path: Path, entity: str, column: str) -> list:
    chunk = next(c for c in RrdReader(path).stream() if c.entity_path == f"/{entity}" and c.is_static
                 and column in c.to_record_batch().schema.names)
    return chunk.to_record_batch().column(column)[0].as_py()


def temporal_column(path: Path, entity: str, column: str) -> list:
    return [row for c in RrdReader(path).stream() if c.entity_path == f"/{entity}" and not c.is_static
            for row in c.to_record_batch().column(column).to_pylist()]


@pytest.fixture(scope="module")
def written(tmp_path_factory: pytest.TempPathFactory):
    log, links, reference_path = benchmark.synthetic_run(300, seed=5)
    scenario = load_scenario("paper-identical")
    path = write_recording(tmp_path_factory.mktemp("view") / "run.rrd", log, links, reference_path,
                           settings=run_settings(scenario, "mpc-tuned", 5), metrics=run_metrics(log))
    return log, path


def test_panel_names_carry_the_units_and_the_magnification(written) -> None:
    log, path = written
    names = read_panel_names(path)
    for expected in ("error x [mm]", "error y [mm]", "error psi [mrad]"):
        assert expected in names
    assert any(n.startswith("torques [N m]") for n in names)
    assert any(n.startswith("pose x [mm]") for n in names) and any(n.startswith("velocity psi [mrad/s]") for n in names)
    assert any(n.startswith("measurement pose noise [mm, mrad]") for n in names)
    assert any(n.startswith("measurement velocity noise [mm/s, mrad/s]") for n in names)
    assert any(n.startswith("wrench noise [N, N m]") for n in names)
    robot = next(n for n in names if n.startswith("robot"))
    assert f"error vector x{magnification(log):g}" in robot
    assert any(n.startswith("zoom on the platform [mm]") for n in names)


def test_q_y_and_the_prediction_error_std_have_panels_of_their_own(written) -> None:
    _, path = written
    names = read_panel_names(path)
    assert "prediction_error_std" in names
    q_y = [n for n in names if n.startswith("q_y")]
    assert q_y == ["q_y: x orange, y bluish green"]


def test_the_palette_is_okabe_ito_and_actual_reference_and_drives_differ(written) -> None:
    _, path = written
    def colour(entity: str) -> tuple[int, int, int]:
        (packed,) = static_column(path, entity, "SeriesLines:colors")
        return tuple(int(packed) >> shift & 0xFF for shift in (24, 16, 8))
    palette = set(OKABE_ITO.values())
    actual, reference, measured = (colour(f"pose/{k}/x") for k in ("actual", "reference", "measured"))
    drives = [colour(f"torque/u{d}") for d in range(1, 5)]
    assert {actual, reference, measured, *drives} <= palette
    assert len({actual, reference, measured}) == 3 and len(set(drives)) == 4
    assert drives == list(DRIVE_COLORS)


def test_no_panel_shows_a_legend_over_its_data(written) -> None:
    _, path = written
    reader = RrdReader(path)
    legends = [row for store in reader.blueprints() for c in reader.stream(store=store)
               if c.entity_path.endswith("/PlotLegend") for row in c.to_record_batch().column("PlotLegend:visible").to_pylist()]
    assert legends and all(row == [False] for row in legends)
    several = [p for p in panels(written[0], recording._scalar_columns(written[0])) if len(p["series"]) > 1]
    by_colour = {rgb: name for name, rgb in OKABE_ITO.items()}
    for panel in several:  # the title says which colour is which
        assert all(by_colour[rgb] in panel["name"] for rgb in panel["series"].values()), panel["name"]


def test_the_error_arrow_is_the_error_times_the_stated_factor(written) -> None:
    log, path = written
    factor = magnification(log)
    largest = np.max(np.hypot(*log.error[:, :2].T))
    assert factor * largest <= 0.03 < (factor * 2.5 if str(factor)[0] == "2" else factor * 2) * largest
    vectors = np.array(temporal_column(path, "robot/error", "Arrows2D:vectors")).reshape(-1, 2)
    np.testing.assert_allclose(vectors, factor * log.error[:, :2], rtol=1e-6, atol=1e-9)  # float32 storage
    assert static_column(path, "robot/error", "Arrows2D:labels") == [f"error x{factor:g}"]


def test_the_zoom_frame_puts_the_reference_at_the_centre_in_mm(written) -> None:
    log, path = written
    translation = np.array(temporal_column(path, "zoom/frame", "Transform3D:translation")).reshape(-1, 3)
    scale = np.array(temporal_column(path, "zoom/frame", "Transform3D:scale")).reshape(-1, 3)
    segments = np.array(temporal_column(path, "zoom/frame/travelled", "LineStrips2D:strips")).reshape(-1, 2, 2)
    # the platform at step k, seen in the zoom view: translation + scale * y_k
    seen = translation[:, :2] + scale[:, :2] * segments[:, 1]
    expected = 1e3 * (log.y[:, :2] - log.reference[:, :2]) * np.array([1.0, -1.0])
    np.testing.assert_allclose(seen, expected, atol=2e-3)  # mm, float32 positions of ~0.1 m
    np.testing.assert_allclose(segments[1:, 0], log.y[:-1, :2], atol=1e-7)  # joined step to step


def test_the_run_panel_holds_the_settings_and_the_final_metrics(written) -> None:
    log, path = written
    text = static_column(path, "meta/run", "TextDocument:text")[0]
    assert "## Settings" in text and "## Final metrics" in text
    assert "| tuned MPC | Np 10, Qy 0.05, Qu 0.0001" in text
    assert "| timing | Ts 0.01 s, physics step 0.001 s, rk4 |" in text and "| seed | 5 |" in text
    assert "| robot | nominal |" in text
    rms = run_metrics(log).rms_error
    assert f"{1e3 * rms['x']:.4g} mm" in text


def test_the_robot_s_differences_are_listed() -> None:
    scenario = load_scenario("paper-identical")
    heavier = dataclasses.replace(scenario, robot=dataclasses.replace(scenario.robot, platform_mass=2.5))
    assert run_settings(heavier, "h2", 1)["robot"].startswith("platform_mass 2.5 (nominal ")
    assert run_settings(heavier, "h2", 1)["h2 gain"] == "Qy 0.05, Qu 0.0001, a 0.25"


def test_two_recordings_keep_their_own_blueprints(tmp_path: Path) -> None:
    log, links, reference_path = benchmark.synthetic_run(60, seed=1)
    static = dataclasses.replace(log, controller="h2", extras={})
    tuned = dataclasses.replace(log, controller="mpc-tuned")
    a = write_recording(tmp_path / "h2.rrd", static, links, reference_path)
    b = write_recording(tmp_path / "tuned.rrd", tuned, links, reference_path)
    ids = [read_recording_summary(p)["application_id"] for p in (a, b)]
    assert ids[0] != ids[1] and all(i.startswith("moving-slide-synthetic-") for i in ids)
    assert "prediction_error_std" in read_panel_names(b) and "prediction_error_std" not in read_panel_names(a)


def test_peak_rows_keep_each_bucket_s_minimum_and_maximum() -> None:
    rng = np.random.default_rng(3)
    values = rng.standard_normal(1003)
    values[[17, 500]] = [25.0, -30.0]
    rows = peak_rows(values, 10)
    assert np.all(np.diff(rows) > 0) and rows.size <= 2 * 101
    for start in range(0, 1003, 10):  # an independent pass over the buckets
        bucket = values[start:start + 10]
        kept = values[rows[(rows >= start) & (rows < start + 10)]]
        assert kept.max() == bucket.max() and kept.min() == bucket.min()
    np.testing.assert_array_equal(peak_rows(values, 1), np.arange(1003))


def test_a_long_run_is_decimated_keeping_the_torque_peaks(tmp_path: Path, monkeypatch) -> None:
    monkeypatch.setattr(recording, "MAX_ROWS", 400)
    log, links, reference_path = benchmark.synthetic_run(3000, seed=2)
    log.u[1234, 2] = 40.0  # a spike the decimation must keep
    path = write_recording(tmp_path / "long.rrd", log, links, reference_path, metrics=run_metrics(log))
    summary = read_recording_summary(path)
    assert summary["rows"] == recording.expected_rows(log, with_links=True, with_reference_path=True)
    assert 300 <= summary["rows"]["torque/u3"] <= 402 and summary["rows"][recording.CHAINS] <= 401
    t, u3 = read_scalar_series(path, "torque/u3")
    assert u3.max() == 40.0 and abs(t[np.argmax(u3)] - log.t[1234]) < 1e-6
    for d in range(4):
        kept = read_scalar_series(path, f"torque/u{d + 1}")[1]
        assert kept.max() == log.u[:, d].max() and kept.min() == log.u[:, d].min()
    text = static_column(path, "meta/run", "TextDocument:text")[0]
    assert "min and max of every 15 steps" in text
