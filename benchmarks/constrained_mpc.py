"""Constrained MPC step latency against the unconstrained step, on the states of a run along the S.

    python benchmarks/constrained_mpc.py [--scenario paper-identical] [--samples N] [--active 0.1]

The case is built from an unconstrained MPC run of the scenario (its measured states and
reference windows, as benchmarks/run.py): the torque limit is the quantile of the per-step
max |u_i| of that run at which the constrained MPC, replayed over the same states in order,
finds a bound active in the requested share of steps (about 10 %: the plan over the
horizon can touch the limit before the applied torque does, so the quantile is searched,
starting at 1 - share). Timed over the same states, in order (u_{k-1} and the warm start
follow the run):

- the step with the model evaluation (eqs. 37-38) and without it (a table of the run's
  (A_k, B_k), as run.py's 'mpc (no linearise)'), unconstrained and constrained;
- the constrained step without the model on the steps with a bound active only, and daqp's
  share of those;
- a torque-rate limit set the same way (quantile of max |u_k - u_{k-1}| / Ts), alone.

Target (issue 11): the constrained step <= 1.5x the unconstrained step, compared as the
expected cost of a constrained step, share x median(active steps) + (1 - share) x
median(other steps), against the unconstrained median: medians, because a shared machine's
preemptions (milliseconds) swamp means. Means over the fastest 99 % and p99 are printed too.
BLAS single-threaded.
"""

from __future__ import annotations

import argparse
import dataclasses
import os
import statistics
import sys
import time

os.environ.setdefault("OPENBLAS_NUM_THREADS", "1")
_here = os.path.dirname(os.path.abspath(__file__))
sys.path[:] = [p for p in sys.path if os.path.abspath(p or os.curdir) != _here]
_root = os.path.dirname(_here)
if _root not in sys.path:
    sys.path.insert(0, _root)

import numpy as np  # noqa: E402

from benchmarks.controllers import p99  # noqa: E402
from controllers import MPC, MPCSettings  # noqa: E402
from robot import MovingSlide  # noqa: E402
from scenarios.definition.settings import load_scenario  # noqa: E402
from scenarios.running.experiment import run_one  # noqa: E402
from scenarios.simulation.build import build_controller  # noqa: E402
from scenarios.simulation.loop import padded_reference  # noqa: E402

TARGET_RATIO = 1.5


def replay(mpc: MPC, inputs: list[tuple[np.ndarray, np.ndarray]]) -> tuple[list[float], list[bool]]:
    """Step times [us] and bound-active flags of mpc over the inputs, in order, from a reset."""
    mpc.reset()
    times, active = [], []
    for x, r in inputs:
        t0 = time.perf_counter_ns()
        mpc.step(x, r)
        times.append((time.perf_counter_ns() - t0) / 1e3)
        active.append(bool(mpc.diagnostics().get("bounds_active", 0.0)))
    return times, active


def timed(mpc: MPC, inputs: list, samples: int) -> tuple[list[float], np.ndarray]:
    """All step times over repeated in-order replays (>= samples steps; the first replay warms up)."""
    replay(mpc, inputs)
    times, flags = [], []
    while len(times) < samples:
        t, a = replay(mpc, inputs)
        times += t
        flags += a
    return times, np.array(flags)


def limit_for_share(settings: MPCSettings, make, inputs, size: np.ndarray, share: float, field: str
                    ) -> tuple[float, float]:
    """(limit, active share): the quantile of ``size`` at which about ``share`` of the replayed steps
    have a bound active (bisection on the quantile, 12 halvings)."""
    low, high = 1.0 - 4.0 * share, 1.0
    best = None
    for _ in range(12):
        level = 0.5 * (low + high)
        limit = float(np.quantile(size, level))
        mpc = make(dataclasses.replace(settings, constrained=True, **{field: limit}))
        fraction = float(np.mean(replay(mpc, inputs)[1]))
        if best is None or abs(fraction - share) < abs(best[1] - share):
            best = (limit, fraction)
        low, high = (level, high) if fraction > share else (low, level)
    return best


def trimmed_mean(times: list[float]) -> float:
    """Mean [us] of the fastest 99 % of the steps: the cost per step with the active steps
    weighted as they occur, without the millisecond preemptions of a shared machine."""
    kept = sorted(times)[:max(1, int(0.99 * len(times)))]
    return statistics.mean(kept)


def summary(times: list[float]) -> str:
    return (f"median {statistics.median(times):6.1f} us, mean (fastest 99 %) {trimmed_mean(times):6.1f} us, "
            f"p99 {p99(times):7.1f} us")


def ratios(times: list[float], reference: list[float]) -> str:
    return (f"ratio: medians {statistics.median(times) / statistics.median(reference):.2f}, "
            f"means {trimmed_mean(times) / trimmed_mean(reference):.2f}")


def main(argv: list[str] | None = None) -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--scenario", default="paper-identical", help="shipped name or .toml path")
    parser.add_argument("--samples", type=int, default=4000, help="timed steps per case (whole replays)")
    parser.add_argument("--active", type=float, default=0.1, help="share of steps with a bound active")
    args = parser.parse_args(argv)
    scenario = load_scenario(args.scenario)
    slide = MovingSlide(scenario.robot)
    Ts = scenario.timing.Ts
    log = run_one(scenario, "mpc", scenario.seed, None).log
    base = build_controller("mpc", scenario, slide)
    settings = base.settings
    windows = padded_reference(log.reference, base.horizon)
    inputs = [(log.measured[k], windows[k:k + base.horizon + 1]) for k in range(log.steps)]
    models = [slide.discrete_model(x[:3], x[3:], Ts) for x in log.measured]

    def with_model(s: MPCSettings) -> MPC:
        return MPC(s, lambda y, yd: slide.discrete_model(y, yd, Ts))

    def from_table(s: MPCSettings) -> MPC:
        table = iter(())

        def next_model(y, yd):
            nonlocal table
            try:
                return next(table)
            except StopIteration:                  # a new replay: the table from the start
                table = iter(models[1:])
                return models[0]
        return MPC(s, next_model)

    peak = np.abs(log.u).max(axis=1)
    rate = np.abs(np.diff(log.u, axis=0, prepend=np.zeros((1, 4)))).max(axis=1) / Ts
    torque_limit, share = limit_for_share(settings, from_table, inputs, peak, args.active, "torque_limit")
    rate_limit, rate_share = limit_for_share(settings, from_table, inputs, rate, args.active, "torque_rate_limit")
    boxed = dataclasses.replace(settings, constrained=True, torque_limit=torque_limit)
    rated = dataclasses.replace(settings, constrained=True, torque_rate_limit=rate_limit)

    print(f"constrained MPC step latency: {scenario.name}, {log.steps} steps, Np = {settings.horizon}, "
          f"preview {settings.preview}, >= {args.samples} timed steps a case, "
          f"OPENBLAS_NUM_THREADS={os.environ['OPENBLAS_NUM_THREADS']}, load {os.getloadavg()[0]:.2f}")
    print(f"unconstrained run: max |u| {peak.max():.3f} N m, "
          f"90th percentile of max_i |u_i| {np.quantile(peak, 0.9):.3f}")
    print(f"torque_limit = {torque_limit:.4f} N m (quantile {np.mean(peak <= torque_limit):.3f} of max_i |u_i|): "
          f"a bound active in {100 * share:.1f} % of the replayed steps")
    print(f"torque_rate_limit = {rate_limit:.2f} N m/s: a bound active in {100 * rate_share:.1f} % of the steps")
    rows = {}
    for label, make in (("with model", with_model), ("no model", from_table)):
        free, _ = timed(make(settings), inputs, args.samples)
        box, flags = timed(make(boxed), inputs, args.samples)
        active = [t for t, a in zip(box, flags) if a]
        inactive = [t for t, a in zip(box, flags) if not a]
        expected = np.mean(flags) * statistics.median(active) + (1 - np.mean(flags)) * statistics.median(inactive)
        rows[label] = expected / statistics.median(free)
        print(f"{label}:\n  unconstrained      {summary(free)}\n  constrained (box)  {summary(box)}; "
              f"{ratios(box, free)}\n  constrained, the {100 * np.mean(flags):.1f} % of steps with a bound active: "
              f"{summary(active)}\n  constrained, the other steps: {summary(inactive)}\n"
              f"  expected constrained step from the medians of both kinds {expected:.1f} us: "
              f"{rows[label]:.2f}x the unconstrained median")
    free, _ = timed(from_table(settings), inputs, args.samples)
    rate_times, rate_flags = timed(from_table(rated), inputs, args.samples)
    print(f"no model, rate limit only ({100 * np.mean(rate_flags):.1f} % of steps active):\n"
          f"  constrained (rate) {summary(rate_times)}; {ratios(rate_times, free)}")
    for label, ratio in rows.items():
        print(f"target: constrained step {label} <= {TARGET_RATIO}x the unconstrained one: {ratio:.2f} "
              f"{'met' if ratio <= TARGET_RATIO else 'MISS'}")

if __name__ == "__main__":
    main()
