"""MPC step latency with a fixed linear model (the linearisation call costs nothing here).

    python benchmarks/controllers.py [--steps N]      (or: python -m benchmarks.controllers)

Prints median and p99 of MPC.step for Np = 10, 20, 50, 100, and the median of the two parts
that grow with Np: the Cholesky factorisation of the (3 Np x 3 Np) normal matrix and the
prediction blocks of eq. 12. BLAS runs single-threaded unless OPENBLAS_NUM_THREADS is set:
a control loop is one thread, and BLAS threads competing for the cores inflate the p99.
"""

from __future__ import annotations

import argparse
import os
import statistics
import sys
import time

os.environ.setdefault("OPENBLAS_NUM_THREADS", "1")
# Run as a script, this file's folder comes first on sys.path and its name hides the package.
_here = os.path.dirname(os.path.abspath(__file__))
sys.path[:] = [p for p in sys.path if os.path.abspath(p or os.curdir) != _here]

import numpy as np  # noqa: E402
from scipy.linalg import lapack  # noqa: E402

from controllers import MPC, MPCSettings  # noqa: E402
from controllers.mpc import predictions  # noqa: E402

HORIZONS = (10, 20, 50, 100)


def double_integrator(Ts: float = 0.01) -> tuple[np.ndarray, np.ndarray]:
    """ZOH double integrator with a fixed 3 x 4 input map, roughly the size of eqs. 39-40."""
    M = np.array([[-1.1, -1.1, 1.1, 1.1], [1.07, -1.06, -1.07, 1.06], [-35.6, -34.8, -35.6, -34.8]])
    I, Z = np.eye(3), np.zeros((3, 3))
    return np.block([[I, Ts * I], [Z, I]]), np.vstack([Ts**2 / 2 * M, Ts * M])


def timings_us(call, steps: int) -> list[float]:
    for _ in range(20):
        call()
    out = []
    for _ in range(steps):
        t0 = time.perf_counter_ns()
        call()
        out.append((time.perf_counter_ns() - t0) / 1e3)
    return out


def p99(samples: list[float]) -> float:
    return statistics.quantiles(samples, n=100)[98]


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--steps", type=int, default=2000, help="timed steps per horizon")
    steps = parser.parse_args().steps
    A, B = double_integrator()
    rng = np.random.default_rng(0)
    print(f"MPC.step latency [us], {steps} steps, OPENBLAS_NUM_THREADS={os.environ['OPENBLAS_NUM_THREADS']}")
    print(f"{'Np':>4} {'median':>9} {'p99':>9} {'Cholesky':>9} {'eq. 12':>8}  share of median")
    for Np in HORIZONS:
        mpc = MPC(MPCSettings(horizon=Np, preview=True), lambda y, yd: (A, B))
        x, r = 1e-3 * rng.standard_normal(6), 1e-2 * rng.standard_normal((Np + 1, 3))
        step = timings_us(lambda: mpc.step(x, r), steps)
        g = rng.standard_normal((3 * Np, 3 * Np))
        S = np.asfortranarray(g @ g.T + np.eye(3 * Np))
        chol = statistics.median(timings_us(lambda: lapack.dpotrf(S, lower=0, clean=0), steps // 4))
        pred = statistics.median(timings_us(lambda: predictions(A, B, x[:, None], Np), steps // 4))
        med = statistics.median(step)
        print(f"{Np:>4} {med:>9.1f} {p99(step):>9.1f} {chol:>9.1f} {pred:>8.1f}  "
              f"Cholesky {100 * chol / med:.0f}%, eq. 12 {100 * pred / med:.0f}%")
    print("targets: median <= 100 us at Np = 10, <= 1000 us at Np = 100")


if __name__ == "__main__":
    main()
