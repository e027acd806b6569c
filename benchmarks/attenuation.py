"""Timings and accuracy of the disturbance layer of synthesis: sampling a shaping filter, the
spectral mean-anisotropy estimate, and one three-design attenuation comparison on the paper
plant; then the estimator's error over seeds, and the power gains of the paper plant's
three designs (both weight sets, a = 0.25) under white noise and each design's worst case.

Run: python benchmarks/attenuation.py [--repeats N] [--samples N] [--seeds N]
(or python -m benchmarks.attenuation). Timings are medians over repeats, single-threaded BLAS.
"""

from __future__ import annotations

import argparse
import os
import sys

os.environ.setdefault("OPENBLAS_NUM_THREADS", "1")
# Run as a script, this file's folder comes first on sys.path and its name hides the package.
_here = os.path.dirname(os.path.abspath(__file__))
sys.path[:] = [p for p in sys.path if os.path.abspath(p or os.curdir) != _here]
_root = os.path.dirname(_here)
if _root not in sys.path:
    sys.path.insert(0, _root)

import numpy as np  # noqa: E402

from benchmarks.synthesis import median_ms  # noqa: E402
from synthesis.anisotropy_estimate import estimate_mean_anisotropy  # noqa: E402
from synthesis.attenuation import DESIGNS, compare_designs, design_gains  # noqa: E402
from synthesis.plant import paper_plant  # noqa: E402
from synthesis.sampling import sample  # noqa: E402
from synthesis.shaping import anisotropic_filter  # noqa: E402

WEIGHTS = {"identical": (5e-2, 1e-4), "best": (0.7, 5e-5)}
LEVEL = 0.25


def timings(repeats: int, samples: int) -> None:
    plant = paper_plant()
    gains = design_gains(plant, LEVEL)
    f = anisotropic_filter(0.5, 6, rng=np.random.default_rng(0)).filter  # 12 states
    w = sample(f, samples, np.random.default_rng(1))
    print(f"N = {samples}, median of {repeats}:")
    rows = [("sample (6 channels, 12-state filter)",
             lambda: sample(f, samples, np.random.default_rng(1))),
            ("estimate_mean_anisotropy (6 channels)", lambda: estimate_mean_anisotropy(w)),
            ("compare_designs worst-case:anisotropic",
             lambda: compare_designs(plant, "worst-case:anisotropic", LEVEL, samples,
                                     gains=gains))]
    for label, fn in rows:
        print(f"  {label:<42} {median_ms(fn, repeats):9.1f} ms")


def estimator_accuracy(samples: int, seeds: int) -> None:
    print(f"\nestimate - exact mean anisotropy, N = {samples}, {seeds} shapes and sequences "
          f"(random all-pole shape of order 2):")
    print(f"  {'m':>2} {'level':>6} {'mean':>9} {'max |.|':>9}")
    for m, levels in ((1, (0.1, 0.25, 0.5, 1.0)), (6, (0.1, 0.25, 0.5, 1.0, 2.0))):
        for level in levels:
            errors = []
            for seed in range(seeds):
                filt = anisotropic_filter(level, m, rng=np.random.default_rng(seed))
                w = sample(filt.filter, samples, np.random.default_rng(1000 + seed))
                errors.append(estimate_mean_anisotropy(w).value - filt.mean_anisotropy)
            print(f"  {m:2d} {level:6.2f} {np.mean(errors):+9.4f} {np.max(np.abs(errors)):9.4f}")


def paper_gains(samples: int) -> None:
    print(f"\npower gains RMS(z)/RMS(w) on the paper plant, a = {LEVEL}, N = {samples}, "
          f"seed 0 [95 % CI] (exact):")
    for label, (qy, qu) in WEIGHTS.items():
        plant = paper_plant(qy, qu)
        gains = design_gains(plant, LEVEL)
        for spec in ("white",) + tuple(f"worst-case:{name}" for name in DESIGNS):
            c = compare_designs(plant, spec, LEVEL, samples, seed=0, gains=gains)
            d = c.disturbance
            print(f"  {label} qy {qy:g} qu {qu:g}, {spec}: A = {d.mean_anisotropy:.9f}, "
                  f"estimated {d.estimated_mean_anisotropy:.4f}, best {c.best()}")
            for name, r in c.designs.items():
                lo, hi = r.power_gain_ci95
                print(f"    {name:<11} {r.power_gain:.5f} [{lo:.5f}, {hi:.5f}] "
                      f"({r.expected_power_gain:.5f})  ||T||_a {r.anisotropic_norm:.5f}  "
                      f"||T||_2/sqrt(m_w) {r.h2_norm / np.sqrt(plant.m_w):.5f}")


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--repeats", type=int, default=5)
    parser.add_argument("--samples", type=int, default=200_000)
    parser.add_argument("--seeds", type=int, default=10)
    args = parser.parse_args()
    timings(args.repeats, args.samples)
    estimator_accuracy(args.samples, args.seeds)
    paper_gains(args.samples)


if __name__ == "__main__":
    main()
