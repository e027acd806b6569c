"""The Rerun recording: what is written is what is read back, row for row."""

from __future__ import annotations

import dataclasses
import importlib.util
import subprocess
import sys
from concurrent.futures import ThreadPoolExecutor
from pathlib import Path

import numpy as np
import pytest
from rerun.chunk import RrdReader

from scenarios.output.recording import (
    CHAINS,
    META,
    PLATFORM_OUTLINE,
    REFERENCE_PATH,
    SCALAR_SERIES,
    TRAVELLED_PATH,
    expected_rows,
    read_recording_summary,
    read_scalar_series,
    write_recording,
)
from scenarios.simulation.runlog import RunLog

BENCHMARK = Path(__file__).resolve().parents[3] / "benchmarks" / "recording.py"
_spec = importlib.util.spec_from_file_location("recording_benchmark", BENCHMARK)
benchmark = importlib.util.module_from_spec(_spec)
_spec.loader.exec_module(benchmark)


def truncated(log: RunLog, rows: int, status: str) -> RunLog:
    """The first ``rows`` rows of ``log``, as the loop leaves them after stopping early."""
    per_step = {f.name: getattr(log, f.name)[:rows] for f in dataclasses.fields(RunLog)
                if isinstance(getattr(log, f.name), np.ndarray)}
    extras = {name: values[:rows] for name, values in log.extras.items()}
    disturbances = {name: values[:rows] for name, values in log.disturbances.items()}
    return dataclasses.replace(log, **per_step, extras=extras, disturbances=disturbances, status=status)


def run_document(path: Path) -> str:
    chunk = next(c for c in RrdReader(path).stream() if c.entity_path == f"/{META}")
    (text,) = chunk.to_record_batch().column("TextDocument:text")[0].as_py()
    return text


@pytest.fixture(scope="module")
def full(tmp_path_factory: pytest.TempPathFactory) -> tuple[RunLog, Path]:
    log, links, reference_path = benchmark.synthetic_run(900, seed=7)
    path = write_recording(tmp_path_factory.mktemp("full") / "run.rrd", log, links, reference_path)
    return log, path


def test_full_run_has_one_row_per_step_and_a_blueprint(full: tuple[RunLog, Path]) -> None:
    log, path = full
    summary = read_recording_summary(path)
    assert summary["rows"] == expected_rows(log, with_links=True, with_reference_path=True)
    assert len(SCALAR_SERIES) == 14
    for entity in (*SCALAR_SERIES, "extras/q_y", "disturbance/measurement", CHAINS, PLATFORM_OUTLINE):
        assert summary["rows"][entity] == 900, entity
    assert summary["rows"]["events/marks"] == 4
    assert summary["rows"]["events/noise_windows"] == 6
    assert {META, REFERENCE_PATH, TRAVELLED_PATH} <= set(summary["static"])
    assert summary["has_blueprint"] is True
    assert summary["complete"] is True


def test_values_read_back_equal_the_written_ones(full: tuple[RunLog, Path]) -> None:
    log, path = full
    t, error_x = read_scalar_series(path, "error/x")
    np.testing.assert_array_equal(error_x, log.error[:, 0])
    _, measurement = read_scalar_series(path, "disturbance/measurement")
    np.testing.assert_array_equal(measurement, log.disturbances["measurement"])
    assert np.max(np.abs(t - log.t)) < 2e-9  # the time line is stored in integer nanoseconds
    np.testing.assert_array_equal(read_scalar_series(path, "torque/u3")[1], log.u[:, 2])
    np.testing.assert_array_equal(read_scalar_series(path, "extras/q_y")[1], log.extras["q_y"])
    assert "| seed | 7 |" in run_document(path)


def test_chains_hold_four_strips_of_three_points_per_step(full: tuple[RunLog, Path]) -> None:
    _, path = full
    chunks = [c for c in RrdReader(path).stream() if c.entity_path == f"/{CHAINS}" and not c.is_static]
    strips = [row for c in chunks for row in c.to_record_batch().column("LineStrips2D:strips").to_pylist()]
    assert len(strips) == 900
    assert {len(row) for row in strips} == {4}
    assert {len(strip) for row in strips for strip in row} == {3}


def test_partial_diverged_run_records_its_rows(tmp_path: Path) -> None:
    log, links, reference_path = benchmark.synthetic_run(900, seed=3)
    partial = truncated(log, 123, "diverged: loop-closure violation 1e-3 m")
    path = write_recording(tmp_path / "diverged.rrd", partial, links[:123], reference_path)
    summary = read_recording_summary(path)
    assert summary["rows"] == expected_rows(partial, with_links=True, with_reference_path=True)
    assert summary["rows"]["error/x"] == 123
    assert summary["has_blueprint"] and summary["complete"]
    np.testing.assert_array_equal(read_scalar_series(path, "error/x")[1], partial.error[:, 0])
    assert "| status | diverged: loop-closure violation 1e-3 m |" in run_document(path)


def test_zero_row_run_records_only_static_parts_and_events(tmp_path: Path) -> None:
    log, _, reference_path = benchmark.synthetic_run(900)
    empty = truncated(log, 0, "interrupted")
    summary = read_recording_summary(write_recording(tmp_path / "empty.rrd", empty, None, reference_path))
    assert summary["rows"] == {META: 0, "robot": 0, REFERENCE_PATH: 0, "events/marks": 4, "events/noise_windows": 6}
    assert summary["has_blueprint"] and summary["complete"]


def test_without_link_points_the_robot_is_the_platform_points_only(tmp_path: Path) -> None:
    log, _, _ = benchmark.synthetic_run(50)
    summary = read_recording_summary(write_recording(tmp_path / "nolinks.rrd", log, None, None))
    assert summary["rows"] == expected_rows(log, with_links=False, with_reference_path=False)
    assert CHAINS not in summary["rows"] and REFERENCE_PATH not in summary["rows"]
    assert summary["rows"]["robot/platform/actual"] == 50


@pytest.mark.parametrize(
    ("change", "message"),
    [
        (lambda log, links: (dataclasses.replace(log, u=log.u[:, :3]), links), r"RunLog\.u has shape \(20, 3\)"),
        (lambda log, links: (log, links[:, :3]), r"link_points has shape \(20, 3, 3, 2\)"),
        (lambda log, links: (dataclasses.replace(log, extras={"q_y": np.zeros(19)}), links), r"extras\['q_y'\]"),
    ],
)
def test_inconsistent_shapes_are_rejected_before_any_file(tmp_path: Path, change, message: str) -> None:
    log, links = change(*benchmark.synthetic_run(20)[:2])
    with pytest.raises(ValueError, match=message):
        write_recording(tmp_path / "bad.rrd", log, links, None)
    assert not (tmp_path / "bad.rrd").exists()


def test_concurrent_recordings_in_one_process_do_not_mix(tmp_path: Path) -> None:
    steps = [40, 41, 42, 43, 44, 45]

    def write(n: int) -> Path:
        log, links, reference_path = benchmark.synthetic_run(n, seed=n)
        return write_recording(tmp_path / f"run{n}.rrd", log, links, reference_path)

    with ThreadPoolExecutor(max_workers=3) as pool:
        paths = list(pool.map(write, steps))
    summaries = [read_recording_summary(p) for p in paths]
    assert [s["rows"]["error/x"] for s in summaries] == steps
    assert [s["rows"][CHAINS] for s in summaries] == steps
    assert len({s["recording_id"] for s in summaries}) == len(steps)


def test_parallel_processes_write_complete_files(tmp_path: Path) -> None:
    runs = {300: tmp_path / "a", 500: tmp_path / "b"}
    processes = [
        subprocess.Popen([sys.executable, str(BENCHMARK), "--steps", str(n), "--repeats", "2", "--out", str(out)],
                         stdout=subprocess.PIPE, text=True)
        for n, out in runs.items()
    ]
    outputs = [p.communicate(timeout=60)[0] for p in processes]
    assert [p.returncode for p in processes] == [0, 0]
    assert outputs[0].startswith("300 steps: write ") and outputs[1].startswith("500 steps: write ")
    for n, out in runs.items():
        for path in sorted(out.glob("run*.rrd")):
            summary = read_recording_summary(path)
            assert summary["rows"]["error/x"] == n and summary["complete"], path
        assert len(list(out.glob("run*.rrd"))) == 2
