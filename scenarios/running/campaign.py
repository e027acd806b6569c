"""Campaigns: many runs of a validated :class:`~scenarios.definition.campaign.Campaign` on Dask
distributed, results appended to Parquet as they finish.

The unit of work is a *group*: one grid cell and one seed, every campaign controller run on
the same noise, so that the claims (which compare controllers) are evaluated where the runs
are. Each distinct static design is synthesised once, as its own task, and shipped to the
groups that need it. Workers call the library in-process and import it once.

Results are crash-safe: each finished group is one Parquet part file written beside its
place and renamed when whole, so a killed campaign loses at most the groups in flight;
``resume`` skips every group whose part is there (keyed by a hash of the group's full resolved
settings). The part files are merged into ``runs.parquet`` (sorted by cell, seed and
controller order, so the same campaign gives the same rows, wall times aside, whatever the
number of workers or the engine) and summarised in ``summary.json``.

Examples
--------
>>> from scenarios.definition.campaign import campaign_from_dict
>>> from scenarios.running.campaign import run_campaign
>>> c = campaign_from_dict({"scenario": "paper-identical", "controllers": ["h2"],
...                         "seeds": [1]}, "example")
>>> report = run_campaign(c, Path("/tmp/example-campaign"), workers=1)  # doctest: +SKIP
>>> report.runs_done  # doctest: +SKIP
1
"""

from __future__ import annotations

import hashlib
import json
import os
import signal
import threading
import time
import uuid
from collections.abc import Callable, Iterator
from contextlib import contextmanager
from dataclasses import dataclass
from pathlib import Path
from typing import Any

from moving_slide.errors import BadInput
from scenarios.definition.campaign import Campaign, Cell, scenario_digest
from scenarios.definition.settings import Scenario
from synthesis.registry import METHODS

CAMPAIGN_VERSION = 1
RECORD_CHOICES = ("none", "failed", "all")
STATIC = tuple(METHODS)  # the static controllers: one per registered synthesis method
MANIFEST = "campaign.json"
PARTS = "parts"
RUNS = "runs.parquet"
SCHEDULER_TIMEOUT_S = 10.0
# Up-front time estimate, from benchmarks/run.py (README, Performance): the RK4 physics floor
# costs 212 us a 10 ms step; each controller's closed loop is that times its ratio.
FLOOR_S_PER_STEP = 0.191 / 901
LOOP_RATIO = {"mpc": 1.63, "mpc-tuned": 1.71, "h2": 1.12, "hinf": 1.11, "anisotropic": 1.11}
DESIGN_S = 0.1


@dataclass(frozen=True)
class Group:
    """One cell and one seed: the unit of work."""

    cell: Cell
    seed: int
    key: str


@dataclass(frozen=True)
class CampaignReport:
    """What :func:`run_campaign` did."""

    folder: Path
    groups_total: int
    groups_skipped: int   # already in the folder (resume)
    groups_done: int      # run now
    runs_done: int
    runs_failed: int      # a worker died twice, or a synthesis failed: reported, never lost
    interrupted: bool
    wall_s: float         # the whole call
    cluster_s: float      # of which starting (or connecting to) the cluster
    worker_peak_rss_mb: float  # the largest peak resident memory of a worker (0 if none ran)


def run_key(scenario: Scenario, controller: str, seed: int) -> str:
    """Hash of one run's full resolved settings."""
    text = f"v{CAMPAIGN_VERSION}:{scenario_digest(scenario)}:{controller}:{seed}"
    return hashlib.sha256(text.encode()).hexdigest()[:32]


def plan(campaign: Campaign) -> list[Group]:
    """Every group of the campaign, in cell and seed order."""
    groups = []
    for cell in campaign.cells:
        digest = scenario_digest(cell.scenario)
        for seed in campaign.seeds:
            text = f"v{CAMPAIGN_VERSION}:{digest}:{','.join(campaign.controllers)}:{seed}"
            groups.append(Group(cell, seed, hashlib.sha256(text.encode()).hexdigest()[:32]))
    return groups


def estimate_seconds(campaign: Campaign, groups: int, workers: int) -> float:
    """A lower bound on the wall time of ``groups`` groups on ``workers`` workers: their
    stepping loops and designs at the benchmark's per-step costs. Twins, error splits and
    claims come on top (the shipped paper-claims took 2.4 times this), so the CLI says "at
    least"; the live ETA comes from the measured throughput."""
    steps = campaign.cells[0].scenario.duration / campaign.cells[0].scenario.timing.Ts
    per_group = sum(LOOP_RATIO.get(c, 2.0) for c in campaign.controllers) * steps * FLOOR_S_PER_STEP
    designs = len(campaign.cells) * sum(c in STATIC for c in campaign.controllers)
    return (groups * per_group + designs * DESIGN_S) / max(workers, 1)


# --- what a worker runs -------------------------------------------------------------------

def design_task(scenario: Scenario, method: str) -> Any:
    """The design (a ``SynthesisResult``) or, if synthesis fails, the failure as text."""
    from scenarios.simulation.gains import scenario_gains
    from synthesis.statefbk import SynthesisError
    try:
        return scenario_gains(scenario, method)
    except SynthesisError as error:
        return f"synthesis failed: {error}"


def run_group(scenario: Scenario, controllers: tuple[str, ...], seed: int, gains: dict[str, Any],
              record: str, folder: str, cell: int) -> list[dict[str, Any]]:
    """Every controller on one cell and seed; one row per run, the group's claims on each."""
    from scenarios.evaluation.claims import evaluate
    from scenarios.evaluation.columns import claim_id, flatten
    from scenarios.running.experiment import run_one

    rows, metrics, logs = [], {}, {}
    for name in controllers:
        row: dict[str, Any] = {"controller": name, "seed": seed,
                               "run_key": run_key(scenario, name, seed)}
        design = gains.get(name)
        if isinstance(design, str):
            rows.append({**row, "status_code": "failed", "status": design})
            continue
        out = None if record == "none" else Path(folder) / f"cell{cell}-{name}-seed{seed}.rrd"
        outcome = run_one(scenario, name, seed, out, gains=design,
                          record_if=None if record == "all" else (lambda log: not log.completed))
        metrics[name], logs[name] = outcome.metrics, outcome.log
        code = "completed" if outcome.log.completed else outcome.log.status.split(" ")[0]
        rows.append({**row, "status_code": code, **flatten(outcome.metrics),
                     "recording": outcome.recording or ""})
    claims = {f"claim_{claim_id(c)}": c["holds"] for c in evaluate(metrics, logs)}
    return [{**row, **claims} for row in rows]


# --- the results folder -------------------------------------------------------------------

def manifest(campaign: Campaign) -> dict[str, Any]:
    return {"version": CAMPAIGN_VERSION, "digest": campaign.digest, "name": campaign.name,
            "description": campaign.description, "axes": list(campaign.axes),
            "controllers": list(campaign.controllers), "seeds": list(campaign.seeds),
            "cells": [{"index": c.index, "label": c.label,
                       "values": {k: v for k, v in c.values},
                       "scenario": c.scenario.name, "baseline": c.scenario.baseline}
                      for c in campaign.cells]}


def prepare_folder(campaign: Campaign, folder: Path, resume: bool) -> set[str]:
    """Check (or create) the results folder; the group keys already done there."""
    if folder.exists() and not folder.is_dir():
        raise BadInput(f"campaign folder {str(folder)!r} is a file, not a folder")
    existing = folder / MANIFEST
    if existing.is_file():
        try:
            digest = json.loads(existing.read_text())["digest"]
        except (OSError, ValueError, KeyError) as error:
            raise BadInput(f"campaign folder {str(folder)!r}: unreadable {MANIFEST} ({error})") from None
        if digest != campaign.digest:
            raise BadInput(f"campaign folder {str(folder)!r} holds a different campaign; "
                             "choose another folder")
        if not resume:
            raise BadInput(f"campaign folder {str(folder)!r} holds this campaign already; "
                             "resume it, or choose another folder")
    elif folder.is_dir() and any(folder.iterdir()):
        raise BadInput(f"campaign folder {str(folder)!r} is not empty and holds no campaign")
    (folder / PARTS).mkdir(parents=True, exist_ok=True)
    _write_atomic(folder / MANIFEST, json.dumps(manifest(campaign), indent=1).encode())
    for stale in (folder / PARTS).glob("*.tmp"):  # a part being written when the campaign died
        stale.unlink(missing_ok=True)
    return {p.stem for p in (folder / PARTS).glob("*.parquet") if not _has_failures(p)}


def _has_failures(part: Path) -> bool:
    import pyarrow.parquet as pq
    return "failed" in pq.read_table(part, columns=["status_code"]).column(0).to_pylist()


def _write_atomic(path: Path, data: bytes) -> None:
    temporary = path.with_name(f".{path.name}.{uuid.uuid4().hex}.tmp")
    temporary.write_bytes(data)
    os.replace(temporary, path)


def write_part(folder: Path, group: Group, axes: tuple[str, ...], rows: list[dict[str, Any]]) -> None:
    """One finished group as ``parts/<key>.parquet``, renamed into place when whole."""
    import pyarrow as pa
    import pyarrow.parquet as pq

    values = {key: (json.dumps(v) if isinstance(v, (list, tuple)) else v) for key, v in group.cell.values}
    table = pa.Table.from_pylist([{"cell": group.cell.index, **{a: values[a] for a in axes},
                                   "group_key": group.key, **row} for row in rows])
    temporary = folder / PARTS / f"{group.key}.{uuid.uuid4().hex}.tmp"
    pq.write_table(table, temporary)
    os.replace(temporary, folder / PARTS / f"{group.key}.parquet")


def merge_parts(folder: Path, controllers: tuple[str, ...]) -> int:
    """``runs.parquet`` from every part, sorted by cell, seed and controller order; its rows."""
    import pyarrow as pa
    import pyarrow.parquet as pq

    parts = sorted((folder / PARTS).glob("*.parquet"))
    if not parts:
        return 0
    table = pa.concat_tables([pq.read_table(p) for p in parts], promote_options="default")
    order = {name: i for i, name in enumerate(controllers)}
    rank = pa.array([order.get(n, len(order)) for n in table.column("controller").to_pylist()])
    table = table.append_column("_order", rank).sort_by(
        [("cell", "ascending"), ("seed", "ascending"), ("_order", "ascending")]).drop(["_order"])
    temporary = folder / f".{RUNS}.{uuid.uuid4().hex}.tmp"
    pq.write_table(table, temporary)
    os.replace(temporary, folder / RUNS)
    return table.num_rows


# --- the engine ---------------------------------------------------------------------------

@contextmanager
def _client(workers: int | None, scheduler: str | None) -> Iterator[Any]:
    """A Dask client: on an embedded LocalCluster (processes, one thread each, BLAS pinned to
    one thread by Dask's own worker environment), or on an existing scheduler."""
    import logging

    import dask
    from distributed import Client, LocalCluster

    if scheduler is not None:
        try:
            client = Client(scheduler, timeout=f"{SCHEDULER_TIMEOUT_S}s")
        except (OSError, TimeoutError) as error:
            raise BadInput(f"scheduler {scheduler!r}: unreachable within {SCHEDULER_TIMEOUT_S:g} s "
                             f"({type(error).__name__})") from None
        try:
            yield client
        finally:
            client.close()
        return
    count = workers or os.cpu_count() or 1
    # a dead worker's task is retried once; a worker holds only the task it runs (saturation 1),
    # so a worker that dies takes no queued innocent task down with it
    with dask.config.set({"distributed.scheduler.allowed-failures": 1,
                          "distributed.scheduler.worker-saturation": 1.0}):
        cluster = LocalCluster(n_workers=count, threads_per_worker=1, processes=True,
                               dashboard_address=None, silence_logs=logging.ERROR)
        client = Client(cluster)
        try:
            yield client
        finally:
            client.close()
            cluster.close()


@contextmanager
def _sigterm_as_interrupt() -> Iterator[None]:
    """SIGTERM stops the campaign as Ctrl-C does (main thread only), unless the caller already
    handles SIGTERM (the CLI's one stop handler, which also sets the exit code)."""
    if (threading.current_thread() is not threading.main_thread()
            or signal.getsignal(signal.SIGTERM) not in (signal.SIG_DFL, None)):
        yield
        return

    def interrupt(number: int, frame: object) -> None:
        raise KeyboardInterrupt

    previous = signal.signal(signal.SIGTERM, interrupt)
    try:
        yield
    finally:
        signal.signal(signal.SIGTERM, previous)


def _failed_rows(group: Group, controllers: tuple[str, ...], why: str) -> list[dict[str, Any]]:
    return [{"controller": name, "seed": group.seed, "run_key": run_key(group.cell.scenario, name, group.seed),
             "status_code": "failed", "status": why} for name in controllers]


Progress = Callable[[int, int, int, float], None]  # (groups done, groups to do, runs failed, elapsed s)


def run_campaign(campaign: Campaign, folder: Path, *, workers: int | None = None,
                 scheduler: str | None = None, resume: bool = False, record: str = "none",
                 progress: Progress | None = None, group_task: Callable[..., list[dict]] = run_group,
                 ) -> CampaignReport:
    """Run every group of ``campaign`` not yet in ``folder``; merge and return a report.

    ``workers``: processes of the embedded LocalCluster (default: as many as cores);
    ``scheduler``: the address of an existing Dask scheduler instead. ``record``: ``none``,
    ``failed`` (keep the ``.rrd`` of every diverged run) or ``all``. A Ctrl-C or SIGTERM stops
    cleanly: finished groups are kept and merged, the report says ``interrupted``.
    """
    if record not in RECORD_CHOICES:
        raise BadInput(f"record: must be one of {', '.join(RECORD_CHOICES)}, got {record!r}")
    if workers is not None and (isinstance(workers, bool) or not 1 <= workers <= 1024):
        raise BadInput(f"workers: must be an integer in [1, 1024], got {workers!r}")
    if workers is not None and scheduler is not None:
        raise BadInput("workers and scheduler: give one of them (a scheduler brings its own workers)")
    folder = Path(folder)
    done = prepare_folder(campaign, folder, resume)
    groups = plan(campaign)
    todo = [g for g in groups if g.key not in done]
    start = time.perf_counter()
    finished = failed = 0
    interrupted = False
    cluster_s = rss = 0.0
    with _sigterm_as_interrupt():
        try:
            if todo:
                from distributed import as_completed
                with _client(workers, scheduler) as client:
                    cluster_s = time.perf_counter() - start
                    futures = _submit(client, campaign, todo, record, str(folder), group_task)
                    if progress is not None:
                        progress(0, len(todo), 0, 0.0)
                    for future in as_completed(list(futures)):
                        group = futures[future]
                        try:
                            rows = future.result()
                        except Exception as error:  # noqa: BLE001  a dead worker or a bug: reported per run
                            rows = _failed_rows(group, campaign.controllers,
                                                f"failed: {type(error).__name__}: {error}")
                        write_part(folder, group, campaign.axes, rows)
                        finished += 1
                        failed += sum(r["status_code"] == "failed" for r in rows)
                        if progress is not None:
                            progress(finished, len(todo), failed, time.perf_counter() - start)
                    rss = max(client.run(_peak_rss_mb).values(), default=0.0)
        except KeyboardInterrupt:
            interrupted = True
    merge_parts(folder, campaign.controllers)
    from scenarios.evaluation.campaign_summary import write_summary
    write_summary(folder)
    return CampaignReport(folder=folder, groups_total=len(groups), groups_skipped=len(groups) - len(todo),
                          groups_done=finished, runs_done=finished * len(campaign.controllers) - failed,
                          runs_failed=failed, interrupted=interrupted,
                          wall_s=time.perf_counter() - start, cluster_s=cluster_s,
                          worker_peak_rss_mb=rss)


def _peak_rss_mb() -> float:
    import resource
    return resource.getrusage(resource.RUSAGE_SELF).ru_maxrss / 1024


def _design_result(future: Any) -> Any:
    """A design's result; a design whose workers died is a failure text, like a synthesis error."""
    try:
        return future.result()
    except Exception as error:  # noqa: BLE001  KilledWorker and the like: the groups report it
        return f"design failed: {type(error).__name__}: {error}"


def _submit(client: Any, campaign: Campaign, todo: list[Group], record: str, folder: str,
            group_task: Callable[..., list[dict]]) -> dict[Any, Group]:
    """Design tasks first (one per distinct design, in parallel), then the groups, each given
    its designs by value: a group then depends on no other task's memory, so Dask queues it
    on the scheduler and a worker that dies takes only the group it was running."""
    from scenarios.simulation.gains import design_key

    keys: dict[str, tuple[Scenario, str]] = {}
    needs = []
    for group in todo:
        scenario = group.cell.scenario
        methods = {m: design_key(scenario, m) for m in campaign.controllers if m in STATIC}
        for method, key in methods.items():
            keys.setdefault(key, (scenario, method))
        needs.append(methods)
    futures = {key: client.submit(design_task, scenario, method, key=f"design-{key}", pure=False,
                                  retries=1) for key, (scenario, method) in keys.items()}
    designs = {key: _design_result(future) for key, future in futures.items()}
    return {client.submit(group_task, group.cell.scenario, campaign.controllers, group.seed,
                          {m: designs[key] for m, key in methods.items()}, record, folder,
                          group.cell.index, key=f"group-{group.key}", pure=False, retries=1): group
            for group, methods in zip(todo, needs)}
