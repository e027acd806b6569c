"""Time per evaluation of the robot model and one plant step (median over repeats).

    python benchmarks/robot_model.py [--repeats 7] [--number 2000]
"""

from __future__ import annotations

import argparse
import statistics
import timeit

import numpy as np

from robot import MovingSlide, MujocoPlant
from scenarios.definition.trajectory import STrajectory

TS = 0.01


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--repeats", type=int, default=7)
    parser.add_argument("--number", type=int, default=2000, help="calls per repeat")
    args = parser.parse_args()

    slide = MovingSlide()
    plant = MujocoPlant(slide, control_period=TS)
    plant_rk4 = MujocoPlant(slide, control_period=TS, integrator="rk4")
    ref = STrajectory().sample(TS)
    k = len(ref.t) // 3                          # a state on the S, moving
    y, yd = ref.y[k], ref.yd[k] + np.array([0.0, 0.0, 0.05])
    u = np.linalg.pinv(slide.dynamics(y, yd)[1]) @ ref.ydd[k]
    plant.reset(y, yd)
    plant_rk4.reset(y, yd)

    cases = {
        "dynamics (f, g)": lambda: slide.dynamics(y, yd),
        "discrete_model (A, B)": lambda: slide.discrete_model(y, yd, TS),
        "linearise (f, g, A, B)": lambda: slide.linearise(y, yd, TS),
        "f, g then A, B (two calls)": lambda: (slide.dynamics(y, yd), slide.discrete_model(y, yd, TS)),
        "plant.step (10 ms, 10 substeps)": lambda: plant.step(u),
        "plant.step, rk4 (10 ms, 10 substeps)": lambda: plant_rk4.step(u),
    }
    print(f"median of {args.repeats} repeats x {args.number} calls")
    for name, fn in cases.items():
        number = args.number if "plant" not in name else max(1, args.number // 4)
        if "plant" in name:
            plant.reset(y, yd)
            plant_rk4.reset(y, yd)
        times = timeit.repeat(fn, number=number, repeat=args.repeats)
        print(f"  {name:<34s} {statistics.median(times) / number * 1e6:8.1f} us")


if __name__ == "__main__":
    main()
