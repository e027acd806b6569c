"""A run is a pure function of (scenario, controller, seed): bit-identical metrics, logs and
recorded series in the same process, in other processes (gains synthesised afresh or read
from the disk cache) and whatever order ``compare`` runs the controllers in."""

from __future__ import annotations

import dataclasses
import json
import os
import subprocess
import sys
from pathlib import Path

import numpy as np
import pytest

from scenarios.definition.settings import CONTROLLERS, load_scenario
from scenarios.evaluation.outcome import RunOutcome
from scenarios.output.recording import SCALAR_SERIES, extras_path, read_scalar_series
from scenarios.output.report import outcome_json
from scenarios.running.experiment import compare, recording_path
from scenarios.simulation.runlog import RunLog

CONSOLE = Path(sys.executable).with_name("moving-slide")
SCENARIO, SEED = "paper-identical", 3
TIMING_KEYS = ("wall_s", "recording")   # the only entries allowed to differ between runs


def _without_timing(entry: dict) -> str:
    """A metrics entry as canonical JSON text (NaN-safe equality), timing keys dropped."""
    return json.dumps({k: v for k, v in entry.items() if k not in TIMING_KEYS}, sort_keys=True)


def _log_arrays(log: RunLog) -> dict[str, np.ndarray]:
    arrays = {f.name: getattr(log, f.name) for f in dataclasses.fields(RunLog)
              if isinstance(getattr(log, f.name), np.ndarray)}
    return arrays | {f"extras.{k}": v for k, v in log.extras.items()}


def _series(path: Path, log_extras: list[str]) -> dict[str, np.ndarray]:
    """Every scalar series of a recording, read back from the file."""
    entities = [*SCALAR_SERIES, *map(extras_path, log_extras)]
    return {entity: np.column_stack(read_scalar_series(path, entity)) for entity in entities}


def _assert_same_series(a: Path, b: Path, extras: list[str]) -> None:
    first, second = _series(a, extras), _series(b, extras)
    for entity, values in first.items():
        np.testing.assert_array_equal(values, second[entity], err_msg=f"{a.name}: {entity}")


@pytest.fixture(scope="module")
def forward(tmp_path_factory: pytest.TempPathFactory) -> tuple[Path, dict[str, RunOutcome]]:
    """All five controllers in the usual order, gains synthesised into an empty cache
    (``folder / "cache"``)."""
    folder = tmp_path_factory.mktemp("forward")
    with pytest.MonkeyPatch.context() as mp:
        mp.setenv("MOVING_SLIDE_CACHE", str(folder / "cache"))
        return folder, compare(load_scenario(SCENARIO), SEED, folder, CONTROLLERS)


def test_order_of_controllers_and_rerun_in_the_same_process_change_nothing(
        forward: tuple[Path, dict[str, RunOutcome]], tmp_path: Path,
        monkeypatch: pytest.MonkeyPatch) -> None:
    first_folder, first = forward
    monkeypatch.setenv("MOVING_SLIDE_CACHE", "off")
    backward = compare(load_scenario(SCENARIO), SEED, tmp_path, CONTROLLERS[::-1])
    assert list(backward) == list(CONTROLLERS[::-1])
    scenario = load_scenario(SCENARIO)
    for name in CONTROLLERS:
        a, b = first[name], backward[name]
        assert a.log.status == "completed" and a.metrics.steps == 901
        assert _without_timing(a.metrics.as_dict()) == _without_timing(b.metrics.as_dict()), name
        arrays_a, arrays_b = _log_arrays(a.log), _log_arrays(b.log)
        assert arrays_a.keys() == arrays_b.keys()
        for key, values in arrays_a.items():
            np.testing.assert_array_equal(values, arrays_b[key], err_msg=f"{name}: {key}")
        _assert_same_series(recording_path(first_folder, scenario, name, SEED),
                            recording_path(tmp_path, scenario, name, SEED), list(a.log.extras))
    assert first["mpc-tuned"].log.extras  # the tuned weights are compared too


def test_two_other_processes_give_the_same_json_and_series(
        forward: tuple[Path, dict[str, RunOutcome]], tmp_path: Path) -> None:
    """``moving-slide compare --json`` twice at once: one synthesising its gains, one reading
    them from the cache the in-process run wrote (the JSON round trip of the gains)."""
    first_folder, first = forward
    cache = first_folder / "cache"
    written = {path.name: path.stat().st_mtime_ns for path in cache.glob("*.json")}
    caches = {"fresh": "off", "cached": str(cache)}
    running = {}
    for key, setting in caches.items():
        (tmp_path / key).mkdir()
        running[key] = subprocess.Popen(
            [str(CONSOLE), "compare", SCENARIO, "--seed", str(SEED), "--json", "--out", str(tmp_path / key)],
            stdout=subprocess.PIPE, stderr=subprocess.PIPE, text=True, stdin=subprocess.DEVNULL,
            env={**os.environ, "MOVING_SLIDE_CACHE": setting})
    outputs = {key: process.communicate(timeout=300) for key, process in running.items()}
    assert {key: p.returncode for key, p in running.items()} == {"fresh": 0, "cached": 0}, outputs
    documents = {key: json.loads(out) for key, (out, _) in outputs.items()}
    assert len(written) == 3  # h2, hinf, anisotropic, read and not rewritten by "cached"
    assert {path.name: path.stat().st_mtime_ns for path in cache.glob("*.json")} == written
    scenario = load_scenario(SCENARIO)
    for document in documents.values():
        assert document["claims"] == documents["fresh"]["claims"]
        assert list(document["controllers"]) == list(CONTROLLERS)
        for name, entry in document["controllers"].items():
            assert _without_timing(entry) == _without_timing(outcome_json(first[name])), name
    for name in CONTROLLERS:
        mine = recording_path(first_folder, scenario, name, SEED)
        for key in caches:
            _assert_same_series(mine, recording_path(tmp_path / key, scenario, name, SEED),
                                list(first[name].log.extras))
