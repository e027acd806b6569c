"""Benchmark of the Rerun recording: wall time to write a 900-step run, the file size and
the size per simulated minute (Ts = 10 ms: 6000 steps a minute; beyond
``recording.MAX_ROWS`` steps the series are decimated and the file stops growing).

Run: ``python benchmarks/recording.py [--steps 900] [--repeats 5] [--out DIR]`` (``--out``
keeps the files ``DIR/run<i>.rrd``; without it they go to a temporary directory). The
synthetic series are white noise, which compresses worst: a real run's file is smaller.
:func:`synthetic_run` is also the test fixture of ``tests/scenarios/test_recording.py``.
"""

from __future__ import annotations

import argparse
import contextlib
import tempfile
import time
from pathlib import Path

import numpy as np

from scenarios.output.recording import write_recording
from scenarios.simulation.runlog import RunLog

TS = 0.01
NOISE_WINDOWS = ((2.2, 3.2), (4.2, 5.2), (6.2, 7.2))
LABELS = {"measurement": ("x [m]", "y [m]", "psi [rad]", "vx [m/s]", "vy [m/s]", "vpsi [rad/s]"),
          "wrench": ("Fx [N]", "Fy [N]", "Mz [N m]")}  # as the loop labels the streams
MARKS = ((0.0, "line"), (2.0, "arc 1"), (4.5, "arc 2"), (7.0, "line"))


def synthetic_run(steps: int = 900, seed: int = 0, status: str = "completed") -> tuple[RunLog, np.ndarray, np.ndarray]:
    """A seeded random RunLog of ``steps`` rows, its link points (steps, 4, 3, 2) and a
    reference path (200, 2): the shapes of a real run, none of its physics."""
    rng = np.random.default_rng(seed)
    t = np.arange(steps) * TS
    reference = np.column_stack([0.1 * np.sin(t), 0.05 * np.sin(2 * t), 0.01 * t])
    y = reference + 1e-4 * rng.standard_normal((steps, 3))
    noise_std = np.where(np.any([(t >= a) & (t < b) for a, b in NOISE_WINDOWS], axis=0), 5e-4, 5e-5)
    measurement = noise_std[:, None] * rng.standard_normal((steps, 6))
    log = RunLog(
        scenario="synthetic", controller="mpc", seed=seed, Ts=TS, t=t, reference=reference, y=y,
        yd=rng.standard_normal((steps, 3)), measured=rng.standard_normal((steps, 6)),
        u=(u := rng.standard_normal((steps, 4))), applied=u,
        loop_violation=1e-9 * rng.random(steps),
        marks=MARKS, noise_windows=NOISE_WINDOWS, status=status, wall_s=1.0,
        extras={"q_y_x": 0.05 + 0.01 * rng.random(steps), "q_y_y": 0.05 + 0.01 * rng.random(steps),
                "prediction_error_std": 1e-4 * rng.random(steps)},
        disturbances={"measurement": measurement, "wrench": 0.1 * rng.standard_normal((steps, 3))},
        disturbance_labels=LABELS,
    )
    bases = np.array([[-0.3, -0.3], [0.3, -0.3], [0.3, 0.3], [-0.3, 0.3]])
    pins = y[:, None, :2] + 0.05 * bases[None] / 0.3
    elbows = 0.5 * (bases[None] + pins) + 0.01 * rng.standard_normal((steps, 4, 2))
    links = np.stack([np.broadcast_to(bases, pins.shape), elbows, pins], axis=2)
    s = np.linspace(0.0, 2 * np.pi, 200)
    return log, links, np.column_stack([0.1 * np.sin(s), 0.05 * np.sin(2 * s)])


def measure(steps: int, repeats: int, directory: Path) -> tuple[float, int]:
    """Median write time [s] of a ``steps``-step recording over ``repeats`` writes, and its size [B]."""
    log, links, reference_path = synthetic_run(steps)
    times = []
    for i in range(repeats):
        start = time.perf_counter()
        path = write_recording(directory / f"run{i}.rrd", log, links, reference_path)
        times.append(time.perf_counter() - start)
    return float(np.median(times)), path.stat().st_size


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--steps", type=int, default=900)
    parser.add_argument("--repeats", type=int, default=5)
    parser.add_argument("--out", type=Path, default=None)
    args = parser.parse_args()
    with tempfile.TemporaryDirectory() if args.out is None else contextlib.nullcontext(args.out) as directory:
        seconds, size = measure(args.steps, args.repeats, Path(directory))
    minutes = args.steps * TS / 60.0
    print(f"{args.steps} steps: write {seconds * 1e3:.1f} ms (median of {args.repeats}), "
          f"{size} bytes ({size / 1024:.1f} KiB), {size / 2**20 / minutes:.2f} MiB per simulated minute")


if __name__ == "__main__":
    main()
