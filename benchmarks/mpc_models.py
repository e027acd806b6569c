"""The MPC's model along the S: the state-dependent form (eqs. 37-38, "sdc") against the exact
discrete Jacobian ("jacobian", robot.jacobian), in tracking and in step latency.

    python benchmarks/mpc_models.py [--scenario paper-identical] [--seeds 3]

For mpc and mpc-tuned, each model: the MuJoCo run of the scenario (its noise, seeds seed ..
seed + n - 1) and its metrics (RMS and max position error, RMS torque and torque rate), and
the median step latency (the model evaluation included); then the RMS pose error of each
model's 1- and Np-step prediction on the same run. Optionally --torque-limit runs both
constrained, --noise-free removes the measurement noise, --platform-mass scales the simulated
robot's platform mass (the controllers keep the nominal model: a payload they do not know).
The controllers are the scenario's, with only MPCSettings.model changed.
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
from controllers import MPC, Controller, TunedMPC  # noqa: E402
from robot import MovingSlide  # noqa: E402
from robot.jacobian import JacobianModel  # noqa: E402
from scenarios.definition.reference import scenario_reference  # noqa: E402
from scenarios.definition.settings import load_scenario  # noqa: E402
from scenarios.evaluation.metrics import run_metrics  # noqa: E402
from scenarios.simulation.build import build_controller  # noqa: E402
from scenarios.simulation.loop import padded_reference, simulate  # noqa: E402

MODELS = ("sdc", "jacobian")


def prediction_errors(log, slide: MovingSlide, Ts: float, horizon: int) -> dict[str, tuple[float, float]]:
    """Per model, the RMS error [m] of the pose (x, y) predicted 1 and ``horizon`` steps ahead, as
    the MPC predicts it: the model made at the true x_k (and u_{k-1}), held over the horizon,
    driven by the torques the run applied, against the true poses; both models on the same run."""
    jacobian = JacobianModel(slide)
    x = np.hstack((log.y, log.yd))
    out = {}
    for model in MODELS:
        first, last = [], []
        for k in range(1, log.steps - horizon):
            if model == "sdc":
                A, B = slide.discrete_model(log.y[k], log.yd[k], Ts)
                d = np.zeros(6)
            else:
                A, B, x_next = jacobian.discrete(log.y[k], log.yd[k], log.u[k - 1], Ts)
                d = x_next - A @ x[k] - B @ log.u[k - 1]
            z = x[k]
            for j in range(horizon):
                z = A @ z + B @ log.u[k + j] + d
                if j == 0:
                    first.append(x[k + 1, :2] - z[:2])
            last.append(x[k + horizon, :2] - z[:2])
        out[model] = (float(np.sqrt(np.mean(np.square(first)))), float(np.sqrt(np.mean(np.square(last)))))
    return out


def variant(name: str, scenario, slide: MovingSlide, model: str, torque_limit: float | None) -> Controller:
    """The scenario's controller ``name`` with MPCSettings.model (and optionally a torque limit) set."""
    base = build_controller(name, scenario, slide)
    Ts = scenario.timing.Ts
    limits = {} if torque_limit is None else {"constrained": True, "torque_limit": torque_limit}
    if model == "sdc":
        def linearise(y, yd):
            return slide.discrete_model(y, yd, Ts)
    else:
        jacobian = JacobianModel(slide)

        def linearise(y, yd, u):
            return jacobian.discrete(y, yd, u, Ts)
    if isinstance(base, TunedMPC):
        tuning = dataclasses.replace(base.tuning, mpc=dataclasses.replace(base.tuning.mpc, model=model, **limits))
        return TunedMPC(tuning, linearise, name=name)
    return MPC(dataclasses.replace(base.settings, model=model, **limits), linearise, name=name)


def main(argv: list[str] | None = None) -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--scenario", default="paper-identical", help="shipped name or .toml path")
    parser.add_argument("--seeds", type=int, default=3, help="runs per controller and model")
    parser.add_argument("--torque-limit", type=float, default=None, help="N m: run both constrained")
    parser.add_argument("--noise-free", action="store_true",
                        help="no measurement noise (the tuned MPC keeps the nominal level the noise gave it)")
    parser.add_argument("--platform-mass", type=float, default=1.0,
                        help="the simulated robot's platform mass over the model's (the controllers keep the model)")
    args = parser.parse_args(argv)
    scenario = load_scenario(args.scenario)
    if args.noise_free:   # the tuned MPC keeps the nominal error std the noise gave it
        nominal = build_controller("mpc-tuned", scenario, MovingSlide(scenario.robot)).tuning.nominal_error_std
        entries = scenario.controllers
        scenario = dataclasses.replace(
            scenario, disturbance=dataclasses.replace(scenario.disturbance, measurement=dataclasses.replace(
                scenario.disturbance.measurement, std=0.0)),
            controllers=dataclasses.replace(entries, mpc_tuned=dataclasses.replace(entries.mpc_tuned,
                                                                                  nominal_error_std=nominal)))
    slide = MovingSlide(scenario.robot.parameters)     # the controllers' model
    # the simulated robot: the platform's mass times --platform-mass ([plant] payload_mass)
    scenario = dataclasses.replace(scenario, plant=dataclasses.replace(
        scenario.plant, payload_mass=(args.platform_mass - 1.0) * scenario.robot.platform_mass))
    reference = scenario_reference(scenario)
    seeds = range(scenario.seed, scenario.seed + args.seeds)
    print(f"{scenario.name}: {len(reference.t)} steps, seeds {list(seeds)}, torque limit {args.torque_limit}, "
          f"platform mass x {args.platform_mass}, "
          f"OPENBLAS_NUM_THREADS={os.environ['OPENBLAS_NUM_THREADS']}, load {os.getloadavg()[0]:.2f}")
    print(f"{'controller':<10} {'model':<9} {'rms_pos_um':>10} {'max_pos_um':>10} {'rms_psi_mrad':>12} "
          f"{'rms_u':>7} {'max_u':>7} {'rms_du/Ts':>9} {'step_us':>8}  status")
    for name in ("mpc", "mpc-tuned"):
        for model in MODELS:
            rows = []
            for seed in seeds:
                controller = variant(name, scenario, slide, model, args.torque_limit)
                log = simulate(scenario, controller, seed, slide, reference)
                m = run_metrics(log)
                position = np.hypot(log.error[:, 0], log.error[:, 1])
                rows.append((m.rms_position_error, float(position.max()), m.rms_error["psi"], m.rms_torque,
                             m.max_torque, m.rms_torque_rate, 1e6 * log.wall_s / log.steps, m.status))
            mean = [statistics.mean(r[i] for r in rows) for i in range(7)]
            status = ", ".join(sorted({r[7] for r in rows}))
            print(f"{name:<10} {model:<9} {1e6 * mean[0]:10.2f} {1e6 * mean[1]:10.2f} {1e3 * mean[2]:12.4f} "
                  f"{mean[3]:7.4f} {mean[4]:7.4f} {mean[5]:9.3f} {mean[6]:8.0f}  {status}")
    print("step_us: the closed loop's wall time per step (controller and MuJoCo), mean over the seeds")
    log = simulate(scenario, variant("mpc", scenario, slide, "sdc", args.torque_limit), scenario.seed, slide, reference)
    for name in ("mpc", "mpc-tuned"):
        for model in MODELS:
            controller = variant(name, scenario, slide, model, args.torque_limit)
            n = controller.horizon
            windows = padded_reference(log.reference, n)
            inputs = [(log.measured[k], windows[k:k + n + 1]) for k in range(log.steps)]
            times = []
            for _ in range(3):                    # in order (u_(k-1) follows the run), 3 replays
                controller.reset()
                for x, r in inputs:
                    t0 = time.perf_counter_ns()
                    controller.step(x, r)
                    times.append((time.perf_counter_ns() - t0) / 1e3)
            print(f"step latency {name} {model}: median {statistics.median(times):.1f} us, p99 {p99(times):.1f} us "
                  f"(on the mpc (sdc) run's states, the model evaluation included)")
    horizon = build_controller("mpc", scenario, slide).settings.horizon
    for model, (one, far) in prediction_errors(log, slide, scenario.timing.Ts, horizon).items():
        print(f"prediction error of the {model} model on the mpc (sdc) run's true states, RMS of x, y: "
              f"1 step {1e9 * one:.3f} nm, {horizon} steps {1e9 * far:.1f} nm")


if __name__ == "__main__":
    main()
