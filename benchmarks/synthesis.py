"""Timings of the synthesis layer: norm evaluations of a 6-state closed loop and the three
designs on the paper plant ('identical' and 'best' weights, a = 0.25).

Run: python benchmarks/synthesis.py [--repeats N] (or python -m benchmarks.synthesis).
Prints medians over repeats. BLAS runs single-threaded unless OPENBLAS_NUM_THREADS is set:
the matrices are 6 x 6 to 25 x 25, where BLAS threads only add overhead.
"""

from __future__ import annotations

import argparse
import os
import statistics
import sys
import time
from collections.abc import Callable

os.environ.setdefault("OPENBLAS_NUM_THREADS", "1")
# Run as a script, this file's folder comes first on sys.path and its name hides the package.
_here = os.path.dirname(os.path.abspath(__file__))
sys.path[:] = [p for p in sys.path if os.path.abspath(p or os.curdir) != _here]

from synthesis import statefbk  # noqa: E402
from synthesis.plant import paper_plant  # noqa: E402
from synthesis.registry import METHODS  # noqa: E402
from synthesis.statefbk import closed_loop, design  # noqa: E402
from synthesis.sysnorm import StateSpace, anisotropic_norm, h2_norm, hinf_norm  # noqa: E402

WEIGHTS = {"identical": (5e-2, 1e-4), "best": (0.7, 5e-5)}
LEVEL = 0.25


def median_ms(fn: Callable[[], object], repeats: int) -> float:
    fn()  # warm-up
    times = []
    for _ in range(repeats):
        start = time.perf_counter()
        fn()
        times.append(time.perf_counter() - start)
    return 1e3 * statistics.median(times)


def norm_timings(repeats: int) -> None:
    plant = paper_plant()
    cl = closed_loop(plant, design(plant, "anisotropic", LEVEL).Kx)
    hinf = hinf_norm(cl)[0]
    print(f"6-state closed loop (paper plant, anisotropic design a = {LEVEL}), "
          f"median of {repeats}:")
    def fresh() -> StateSpace:  # a new object each time: nothing cached (e.g. its poles)
        return StateSpace(cl.A, cl.B, cl.C, cl.D, cl.dt)

    rows = [(f"anisotropic_norm(a={LEVEL})", lambda: anisotropic_norm(fresh(), LEVEL)),
            (f"anisotropic_norm(a={LEVEL}, hinf=...)",
             lambda: anisotropic_norm(fresh(), LEVEL, hinf)),
            ("hinf_norm", lambda: hinf_norm(fresh())),
            ("h2_norm", lambda: h2_norm(fresh())),
            ("StateSpace construction (included above)", fresh)]
    for label, fn in rows:
        print(f"  {label:<42} {median_ms(fn, repeats):7.3f} ms")

def design_table(repeats: int) -> None:
    for label, (qy, qu) in WEIGHTS.items():
        plant = paper_plant(qy, qu)
        print(f"\n'{label}' weights: Qy = {qy:g} I, Qu = {qu:g} I, a = {LEVEL}")
        print(f"  {'method':<12} {'gamma':>11} {'iter':>5} {'solver_s':>9} {'cold_s':>7} "
              f"{'warm_s':>7} | {'h2':>9} {'hinf':>9} {'aniso':>9}")
        for method in METHODS:
            statefbk._build.cache_clear()   # cold: cvxpy problem construction included
            cold = design(plant, method, LEVEL)
            warm = [design(plant, method, LEVEL).wall_s for _ in range(repeats)]
            n = cold.norms
            print(f"  {method:<12} {cold.gamma:11.6g} {cold.iterations:5d} {cold.solve_s:9.4f} "
                  f"{cold.wall_s:7.3f} {statistics.median(warm):7.3f} | {n['h2']:9.6g} "
                  f"{n['hinf']:9.6g} {n['anisotropic']:9.6g}")


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__)
    parser.add_argument("--repeats", type=int, default=200)
    args = parser.parse_args()
    norm_timings(args.repeats)
    design_table(max(3, args.repeats // 40))


if __name__ == "__main__":
    main()
