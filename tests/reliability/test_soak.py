"""Soak: ten minutes of simulated time (the S traversed 67 times, forward and back) with a
static gain and with MPC. Memory stays flat while the loop runs, the loop-closure violation
does not drift, and the long run records and reads back whole. Run with
``python -m pytest -m soak tests/reliability`` (~1.5 min on 2 cores); prints the figures."""

from __future__ import annotations

import os
import resource
import threading
import time
from pathlib import Path

import numpy as np
import pytest

from robot import MovingSlide
from scenarios.definition.reference import scenario_reference
from scenarios.definition.settings import load_scenario, scenario_from_dict
from scenarios.output.recording import SCALAR_SERIES, read_recording_summary, read_scalar_series, write_recording
from scenarios.simulation.build import build_controller
from scenarios.simulation.loop import simulate

TRAVERSALS = 67            # 67 x 9 s = 603 s of simulated time
MINUTE = 60.0
MAX_RSS_GROWTH = 8 << 20   # bytes, between the early and the late part of the loop


def rss_bytes() -> int:
    """Resident set size of this process now (Linux /proc)."""
    with open("/proc/self/statm") as statm:
        return int(statm.read().split()[1]) * os.sysconf("SC_PAGE_SIZE")


class RssSampler:
    """Samples the RSS every ``interval`` seconds on a background thread while in the block."""

    def __init__(self, interval: float = 0.25) -> None:
        self.interval, self.samples, self._stop = interval, [], threading.Event()
        self._thread = threading.Thread(target=self._run, daemon=True)

    def _run(self) -> None:
        while not self._stop.wait(self.interval):
            self.samples.append(rss_bytes())

    def __enter__(self) -> RssSampler:
        self._thread.start()
        return self

    def __exit__(self, *exc: object) -> None:
        self._stop.set()
        self._thread.join()


@pytest.mark.soak
@pytest.mark.parametrize("controller", ["h2", "mpc"])
def test_ten_minutes_flat_memory_no_drift(controller: str, tmp_path: Path,
                                          capsys: pytest.CaptureFixture[str]) -> None:
    base = load_scenario("paper-identical")
    scenario = scenario_from_dict({"name": "soak", "seed": 7, "repeat": TRAVERSALS}, "soak")
    assert scenario.duration >= 600.0 and scenario.disturbance == base.disturbance
    slide = MovingSlide(scenario.robot)
    reference = scenario_reference(scenario)
    law = build_controller(controller, scenario, slide)
    start = time.perf_counter()
    with RssSampler() as sampler:
        log = simulate(scenario, law, scenario.seed, slide, reference)
    loop_s = time.perf_counter() - start
    out = write_recording(tmp_path / f"{controller}.rrd", log, slide.link_points(log.y), reference.path)
    wall_s = time.perf_counter() - start
    peak = resource.getrusage(resource.RUSAGE_SELF).ru_maxrss * 1024

    assert log.status == "completed" and log.steps == reference.t.size == TRAVERSALS * 901
    tenth = len(sampler.samples) // 10
    assert tenth >= 5, "too few RSS samples"
    early = int(np.median(sampler.samples[tenth:2 * tenth]))   # after warm-up
    late = int(np.median(sampler.samples[-tenth:]))
    first = float(np.max(log.loop_violation[log.t < MINUTE]))
    last = float(np.max(log.loop_violation[log.t > log.t[-1] - MINUTE]))
    with capsys.disabled():
        print(f"\nsoak {controller}: {log.t[-1]:.0f} s simulated, {log.steps} steps, loop {loop_s:.1f} s, "
              f"with recording {wall_s:.1f} s ({out.stat().st_size / 2**20:.1f} MiB); peak RSS "
              f"{peak / 2**20:.0f} MiB, RSS early {early / 2**20:.1f} MiB -> late {late / 2**20:.1f} MiB "
              f"({(late - early) / 2**20:+.2f} MiB); loop violation max first minute {first:.3g} m, "
              f"last minute {last:.3g} m; rms position error {np.sqrt(np.mean(np.sum(log.error[:, :2]**2, 1))):.3g} m")
    assert late - early < MAX_RSS_GROWTH
    assert last < 1e-6 and last <= 2.0 * first + 1e-9
    # the error is periodic in the traversals: the last minute tracks as well as the first
    error = np.hypot(*log.error[:, :2].T)
    assert np.max(error[log.t > log.t[-1] - MINUTE]) < 1.5 * np.max(error[log.t < MINUTE])

    summary = read_recording_summary(out)
    assert summary["complete"] and summary["has_blueprint"]
    assert all(summary["rows"][entity] == log.steps for entity in SCALAR_SERIES)
    np.testing.assert_array_equal(read_scalar_series(out, "loop/violation")[1], log.loop_violation)
