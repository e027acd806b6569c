"""Campaigns on Dask: rows as the library computes them in-process, the same rows whatever the
workers or the engine (an embedded LocalCluster, or a real `dask scheduler` with two
`dask worker` processes), resume after a crash, a dying worker reported, folder checks."""

from __future__ import annotations

import json
import os
import shutil
import subprocess
import sys
import time
from pathlib import Path

import cloudpickle
import pyarrow.parquet as pq
import pytest

from scenarios.definition.campaign import campaign_from_dict
from scenarios.evaluation.columns import flatten
from scenarios.running import campaign as engine
from scenarios.running.experiment import run_one

WALL = ("wall_s",)


def short_campaign(path: Path, **changes):
    document = {"scenario": str(path), "controllers": ["h2", "mpc"], "seeds": [1, 2],
                "grid": {"controllers.h2.Qy": [0.05, 0.1]}}
    document.update(changes)
    return campaign_from_dict(document, "test campaign")


def _comparable(value):
    """nan as a marker: a metric that is undefined in a run (no segment change outside the
    bursts) is nan in every copy, and nan != nan."""
    return "nan" if isinstance(value, float) and value != value else value


def rows_without_wall(folder: Path) -> list[dict]:
    return [{k: _comparable(v) for k, v in row.items() if k not in WALL}
            for row in pq.read_table(folder / "runs.parquet").to_pylist()]


@pytest.fixture(scope="module")
def local_run(short_scenario: Path, tmp_path_factory: pytest.TempPathFactory):
    campaign = short_campaign(short_scenario)
    folder = tmp_path_factory.mktemp("local") / "out"
    report = engine.run_campaign(campaign, folder, workers=1)
    return campaign, folder, report


def test_rows_are_the_library_runs(local_run) -> None:
    campaign, folder, report = local_run
    assert (report.groups_total, report.groups_done, report.runs_done, report.runs_failed) == (4, 4, 8, 0)
    rows = pq.read_table(folder / "runs.parquet").to_pylist()
    assert [(r["cell"], r["seed"], r["controller"]) for r in rows] == [
        (c, s, n) for c in (0, 1) for s in (1, 2) for n in ("h2", "mpc")]
    assert {"controllers.h2.Qy", "rms_error_x_m", "rms_error_psi_rad", "rms_torque_Nm",
            "status_code", "run_key", "group_key"} <= set(rows[0])
    # a worker's run is the in-process run, bit for bit
    cell = campaign.cells[1]
    direct = flatten(run_one(cell.scenario, "h2", 2, None).metrics)
    row = next(r for r in rows if (r["cell"], r["seed"], r["controller"]) == (1, 2, "h2"))
    assert row["controllers.h2.Qy"] == 0.1
    assert ({k: _comparable(v) for k, v in direct.items() if k not in WALL}
            == {k: _comparable(row[k]) for k in direct if k not in WALL})
    summary = json.loads((folder / "summary.json").read_text())  # strict JSON: no NaN
    assert summary["cells"][0]["controllers"]["h2"]["n_completed"] == 2


def test_resume_runs_only_what_is_missing(local_run, tmp_path: Path) -> None:
    campaign, folder, _ = local_run
    copy = tmp_path / "copy"
    shutil.copytree(folder, copy)
    parts = sorted((copy / "parts").glob("*.parquet"))
    for part in parts[:2]:
        part.unlink()
    (copy / "parts" / "half-written.0123.tmp").write_bytes(b"PAR1 truncated")  # killed mid-write
    (copy / "runs.parquet").unlink()
    report = engine.run_campaign(campaign, copy, workers=1, resume=True)
    assert (report.groups_skipped, report.groups_done) == (2, 2)
    assert not list((copy / "parts").glob("*.tmp"))
    assert rows_without_wall(copy) == rows_without_wall(folder)


def test_a_real_scheduler_with_two_workers_gives_the_same_rows(local_run, tmp_path: Path) -> None:
    campaign, folder, _ = local_run
    scheduler_file = tmp_path / "scheduler.json"
    env = {**os.environ, "OPENBLAS_NUM_THREADS": "1"}
    cli = [sys.executable, "-m", "dask"]
    processes = [subprocess.Popen(cli + ["scheduler", "--host", "127.0.0.1", "--port", "0",
                                         "--no-dashboard", "--scheduler-file", str(scheduler_file)],
                                  env=env, stdout=subprocess.DEVNULL, stderr=subprocess.DEVNULL)]
    try:
        deadline = time.monotonic() + 60
        while not scheduler_file.is_file() and time.monotonic() < deadline:
            time.sleep(0.2)
        address = json.loads(scheduler_file.read_text())["address"]
        for _ in range(2):
            processes.append(subprocess.Popen(
                cli + ["worker", address, "--nthreads", "1", "--no-dashboard", "--host", "127.0.0.1"],
                env=env, stdout=subprocess.DEVNULL, stderr=subprocess.DEVNULL))
        from distributed import Client
        with Client(address, timeout="30s") as client:
            client.wait_for_workers(2, timeout=60)
        out = tmp_path / "remote"
        report = engine.run_campaign(campaign, out, scheduler=address)
        assert report.runs_done == 8 and report.runs_failed == 0
        assert rows_without_wall(out) == rows_without_wall(folder)
    finally:
        for process in reversed(processes):
            process.terminate()
        for process in processes:
            process.wait(timeout=30)


def dying_group(scenario, controllers, seed, gains, record, folder, cell):
    """Kills its worker: once for seed 1 (the retry succeeds), every time for seed 2."""
    marker = Path(folder) / f"died-{cell}-{seed}"
    if seed == 2 or (seed == 1 and not marker.exists()):
        marker.touch()
        os._exit(1)
    return engine.run_group(scenario, controllers, seed, gains, record, folder, cell)


def test_a_dying_worker_is_retried_once_then_reported(short_scenario: Path, tmp_path: Path) -> None:
    cloudpickle.register_pickle_by_value(sys.modules[__name__])
    campaign = short_campaign(short_scenario, controllers=["h2"], grid={})
    report = engine.run_campaign(campaign, tmp_path / "out", workers=2, group_task=dying_group)
    rows = pq.read_table(tmp_path / "out" / "runs.parquet").to_pylist()
    by_seed = {r["seed"]: r for r in rows}
    assert by_seed[1]["status_code"] == "completed"
    assert by_seed[2]["status_code"] == "failed" and "KilledWorker" in by_seed[2]["status"]
    assert (report.runs_done, report.runs_failed) == (1, 1)


def test_the_results_folder_is_checked_before_any_work(local_run, short_scenario: Path, tmp_path: Path) -> None:
    campaign, folder, _ = local_run
    with pytest.raises(ValueError, match="holds this campaign already; resume it"):
        engine.run_campaign(campaign, folder, workers=1)
    other = short_campaign(short_scenario, seeds=[7])
    with pytest.raises(ValueError, match="holds a different campaign"):
        engine.run_campaign(other, folder, workers=1, resume=True)
    (tmp_path / "stuff").mkdir()
    (tmp_path / "stuff" / "x.txt").write_text("mine")
    with pytest.raises(ValueError, match="is not empty and holds no campaign"):
        engine.run_campaign(campaign, tmp_path / "stuff", workers=1)
    with pytest.raises(ValueError, match="record: must be one of none, failed, all"):
        engine.run_campaign(campaign, tmp_path / "new", record="some")


def test_an_unreachable_scheduler_is_one_line_within_ten_seconds(local_run, tmp_path: Path) -> None:
    campaign, _, _ = local_run
    start = time.monotonic()
    with pytest.raises(ValueError, match=r"scheduler 'tcp://127.0.0.1:9': unreachable within 10 s"):
        engine.run_campaign(campaign, tmp_path / "out", scheduler="tcp://127.0.0.1:9")
    assert time.monotonic() - start < 20
