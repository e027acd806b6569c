"""One benchmark of the whole stack, side by side with the physics floor, in one process.

    python benchmarks/run.py [--scenario paper-identical] [--quick] [--json [FILE]]

- floor: MuJoCo stepping alone (the scenario's integrator and substeps) over the scenario,
  with the torques of a recorded MPC run replayed (the same trajectory, bit for bit);
- closed loop of each controller: the stepping loop (``RunLog.wall_s``), its ratio to the
  floor (median over loop / floor pairs run back to back), and the whole ``run_one`` with
  the recording off and on;
- step latency (median, p99) of each controller on the recorded states, the MPC step also
  without its re-linearisation; the model evaluation (f, g, A, B); MPC step against Np;
- synthesis of each method on the paper plant and the scenario's model plant (the disk
  cache bypassed, cvxpy problem construction included), the 6-state anisotropic norm;
- peak RSS of ``moving-slide compare`` in a subprocess and the size of each ``.rrd``;
- the import time of each CLI command in a fresh process (``cli_import_s``: ``--help``,
  ``model``, ``synth``, ``run`` with its gain cached, ``compare``).

Medians of repeats. BLAS runs single-threaded unless OPENBLAS_NUM_THREADS is set (as in the
other benchmarks: the matrices are small and the loop is one thread). Static gains are
synthesised into a temporary cache, never the user's.
"""

from __future__ import annotations

import argparse
import contextlib
import ctypes
import dataclasses
import glob
import itertools
import json
import os
import platform
import statistics
import subprocess
import sys
import tempfile
import time
from collections.abc import Callable, Iterator
from pathlib import Path

os.environ.setdefault("OPENBLAS_NUM_THREADS", "1")
# Run as a script, this file's folder comes first on sys.path and its name hides the package.
_here = os.path.dirname(os.path.abspath(__file__))
sys.path[:] = [p for p in sys.path if os.path.abspath(p or os.curdir) != _here]
_root = os.path.dirname(_here)
if _root not in sys.path:
    sys.path.insert(0, _root)

import mujoco  # noqa: E402
import numpy as np  # noqa: E402
import pinocchio  # noqa: E402
import scipy  # noqa: E402

from benchmarks.controllers import p99, timings_us  # noqa: E402
from benchmarks.synthesis import median_ms  # noqa: E402
from controllers import MPC  # noqa: E402
from controllers.registry import CONTROLLERS  # noqa: E402
from robot import MovingSlide, MujocoPlant  # noqa: E402
from scenarios.definition.reference import scenario_reference  # noqa: E402
from scenarios.definition.settings import Scenario, load_scenario  # noqa: E402
from scenarios.running.experiment import run_one  # noqa: E402
from scenarios.simulation.build import build_controller  # noqa: E402
from scenarios.simulation.gains import model_plant  # noqa: E402
from scenarios.simulation.loop import padded_reference, simulate  # noqa: E402
from scenarios.simulation.runlog import RunLog  # noqa: E402
from synthesis import statefbk  # noqa: E402
from synthesis.plant import paper_plant  # noqa: E402
from synthesis.registry import METHODS  # noqa: E402
from synthesis.statefbk import closed_loop, design  # noqa: E402
from synthesis.sysnorm import StateSpace, anisotropic_norm  # noqa: E402

HORIZONS = (10, 20, 50, 100)
TARGETS = {"mpc_ratio": 2.0, "static_ratio": 1.2, "mpc_step_np10_us": 100.0,
           "mpc_step_np100_us": 1000.0, "model_eval_us": 30.0, "synthesis_wall_s": 0.2,
           "synthesis_iterations": 20, "anisotropic_norm_ms": 2.0}


@dataclasses.dataclass(frozen=True)
class Budget:
    """Repeats of each measurement."""

    runs: int = 7            # loop / floor pairs per controller; run_one repeats: ceil(runs / 2)
    samples: int = 2000      # timed calls per latency
    designs: int = 3         # cold designs per method and plant
    norms: int = 200         # anisotropic norm evaluations


QUICK = Budget(runs=1, samples=50, designs=1, norms=5)


def median_s(fn: Callable[[], object], repeats: int) -> float:
    """Median wall time [s] of ``fn()`` over ``repeats`` calls (no warm-up)."""
    times = []
    for _ in range(repeats):
        start = time.perf_counter()
        fn()
        times.append(time.perf_counter() - start)
    return statistics.median(times)


def cycling(items: list) -> Callable[[], object]:
    """A call returning the next of ``items``, round and round."""
    return itertools.cycle(items).__next__


def latency(call: Callable[[], object], samples: int) -> dict[str, float]:
    """Median and p99 [us] of ``call`` (warmed up by ``timings_us``)."""
    times = timings_us(call, max(samples, 2))
    return {"median": statistics.median(times), "p99": p99(times)}


# ---------------------------------------------------------------------------- machine
def blas_threads() -> str:
    """OpenBLAS threads numpy runs with (read from its bundled library), or the env setting."""
    libs = os.path.join(os.path.dirname(np.__file__), os.pardir, "numpy.libs", "*openblas*")
    for path in glob.glob(libs):
        getter = getattr(ctypes.CDLL(path), "scipy_openblas_get_num_threads64_", None)
        if getter is not None:
            return str(getter())
    return os.environ.get("OPENBLAS_NUM_THREADS", "unknown")


def machine() -> dict[str, object]:
    """CPU, cores, load, versions and BLAS threads of this run."""
    cpu = platform.processor() or "unknown"
    with contextlib.suppress(OSError):
        cpu = next((line.split(":", 1)[1].strip() for line in Path("/proc/cpuinfo").read_text().splitlines()
                    if line.startswith("model name")), cpu)
    return {"cpu": cpu, "cores": os.cpu_count(), "python": platform.python_version(),
            "numpy": np.__version__, "scipy": scipy.__version__, "mujoco": mujoco.__version__,
            "pinocchio": pinocchio.__version__, "blas_threads": blas_threads(),
            "OPENBLAS_NUM_THREADS": os.environ.get("OPENBLAS_NUM_THREADS", "unset"),
            "load_avg_start": os.getloadavg()[0]}


# ---------------------------------------------------------------------------- closed loop
class PhysicsFloor:
    """MuJoCo alone replaying ``log``'s torques (and its platform wrench stream): the same
    integrator, substeps and trajectory as the closed loop, no controller."""

    def __init__(self, scenario: Scenario, slide: MovingSlide, log: RunLog) -> None:
        timing = scenario.timing
        self.log = log
        self.wrench = log.disturbances.get("wrench", np.zeros((log.steps, 3)))
        self.plant = MujocoPlant(slide, control_period=timing.Ts, timestep=timing.physics_step,
                                 integrator=timing.integrator)
        self.poses = np.empty_like(log.y)

    def replay(self) -> float:
        """Wall time [s] of one replay of the whole run."""
        log, plant, poses, wrench = self.log, self.plant, self.poses, self.wrench
        model, data, nstep = plant.model, plant.data, plant.nstep
        plant.reset(log.y[0], log.yd[0])
        start = time.perf_counter()
        for k in range(log.steps):
            poses[k] = data.qpos[:3]
            data.ctrl[:] = log.u[k]
            data.qfrc_applied[:3] = wrench[k]
            mujoco.mj_step(model, data, nstep)
        return time.perf_counter() - start

    def replay_error(self) -> float:
        """Largest pose difference [m] of the last replay from the log (0: the same trajectory)."""
        return float(np.abs(self.poses - self.log.y).max())


def closed_loops(scenario: Scenario, slide: MovingSlide, floor: PhysicsFloor, budget: Budget,
                 folder: Path) -> tuple[list[float], dict[str, dict[str, float]]]:
    """Floor replays, and per controller: loop wall [s], its ratio to the floor (the median of
    loop / floor over pairs run back to back, so that a changing machine load cancels), and
    run_one [s] without and with the recording."""
    reference = scenario_reference(scenario)
    floors, out = [], {}
    for name in CONTROLLERS:
        controller = build_controller(name, scenario, slide)
        walls, ratios = [], []
        for _ in range(budget.runs):
            floors.append(floor.replay())
            log = simulate(scenario, controller, scenario.seed, slide, reference)
            walls.append(log.wall_s)
            ratios.append(log.wall_s / floors[-1])
        repeats = max(1, (budget.runs + 1) // 2)
        run = median_s(lambda: run_one(scenario, name, scenario.seed, None), repeats)
        path = folder / f"{name}.rrd"
        recorded = median_s(lambda: run_one(scenario, name, scenario.seed, path), repeats)
        out[name] = {"wall_s": statistics.median(walls), "ratio": statistics.median(ratios), "run_s": run,
                     "run_recorded_s": recorded, "status": log.status}
    return floors, out


# ---------------------------------------------------------------------------- latencies
def recorded_inputs(log: RunLog, reference: np.ndarray, horizon: int) -> list[tuple[np.ndarray, np.ndarray]]:
    """(x, r) of every recorded step: the state the controller saw and its reference window."""
    windows = padded_reference(reference, horizon)
    return [(log.measured[k], windows[k:k + horizon + 1]) for k in range(log.steps)]


def step_latencies(scenario: Scenario, slide: MovingSlide, log: RunLog, samples: int
                   ) -> dict[str, dict[str, float]]:
    """controller.step latency [us] on the recorded states; 'mpc (no linearise)' replays the
    step's (A_k, B_k) from a table, so it is the step without the model evaluation."""
    out = {}
    for name in CONTROLLERS:
        controller = build_controller(name, scenario, slide)
        controller.reset()
        inputs = cycling(recorded_inputs(log, log.reference, controller.horizon))
        out[name] = latency(lambda: controller.step(*inputs()), samples)
    mpc = build_controller("mpc", scenario, slide)
    models = [slide.discrete_model(x[:3], x[3:], scenario.timing.Ts) for x in log.measured]
    next_model = cycling(models)
    table = MPC(mpc.settings, lambda y, yd: next_model(), name="table")
    inputs = cycling(recorded_inputs(log, log.reference, table.horizon))
    out["mpc (no linearise)"] = latency(lambda: table.step(*inputs()), samples)
    return out


def model_latency(scenario: Scenario, slide: MovingSlide, log: RunLog, samples: int) -> float:
    """Median [us] of slide.linearise -> (f, g, A, B) on the recorded states."""
    states = cycling(list(log.measured))
    Ts = scenario.timing.Ts

    def evaluate() -> object:
        x = states()
        return slide.linearise(x[:3], x[3:], Ts)
    return latency(evaluate, samples)["median"]


def horizon_latencies(scenario: Scenario, slide: MovingSlide, log: RunLog, samples: int) -> dict[int, float]:
    """Median MPC step [us], linearisation included, for each Np (the scenario's other settings)."""
    out = {}
    entry = scenario.controllers.mpc
    for Np in HORIZONS:
        settings = dataclasses.replace(scenario.controllers, mpc=dataclasses.replace(entry, horizon=Np))
        mpc = build_controller("mpc", dataclasses.replace(scenario, controllers=settings), slide)
        inputs = cycling(recorded_inputs(log, log.reference, mpc.horizon))
        out[Np] = latency(lambda: mpc.step(*inputs()), samples)["median"]
    return out


# ---------------------------------------------------------------------------- synthesis
def synthesis_timings(scenario: Scenario, budget: Budget) -> dict[str, dict[str, dict[str, float]]]:
    """Per plant and method: median cold wall [s] (problem built anew, no disk cache), solver [s], iterations."""
    out: dict[str, dict[str, dict[str, float]]] = {"paper": {}, "model": {}}
    for method in METHODS:
        entry = scenario.controllers.entry(method)
        plants = {"paper": paper_plant(entry.Qy, entry.Qu), "model": model_plant(scenario, entry.Qy, entry.Qu)}
        for label, plant in plants.items():
            walls, results = [], []
            for _ in range(budget.designs):
                statefbk._build.cache_clear()          # cvxpy problem construction included
                start = time.perf_counter()
                results.append(design(plant, method, entry.a))
                walls.append(time.perf_counter() - start)
            out[label][method] = {"wall_s": statistics.median(walls),
                                  "solve_s": statistics.median(r.solve_s for r in results),
                                  "iterations": results[-1].iterations}
    return out


def anisotropic_norm_ms(scenario: Scenario, repeats: int) -> float:
    """Median [ms] of the anisotropic norm of the paper plant's 6-state anisotropic closed loop."""
    entry = scenario.controllers.anisotropic
    plant = paper_plant(entry.Qy, entry.Qu)
    cl = closed_loop(plant, design(plant, "anisotropic", entry.a).Kx)
    # a new StateSpace each time: nothing cached from the previous evaluation (its poles)
    return median_ms(lambda: anisotropic_norm(StateSpace(cl.A, cl.B, cl.C, cl.D, cl.dt), entry.a), repeats)


# ---------------------------------------------------------------------------- CLI imports
def import_seconds(stderr: str) -> float:
    """Total import time [s] in the ``python -X importtime`` report ``stderr``: the sum of the
    cumulative times of the top-level imports (the report's lines at nesting level 0)."""
    total_us = 0
    for line in stderr.splitlines():
        if not line.startswith("import time:"):
            continue
        _, cumulative, name = line.removeprefix("import time:").split("|")
        if cumulative.strip().isdigit() and len(name) - len(name.lstrip()) == 1:
            total_us += int(cumulative)
    return total_us / 1e6


def cli_imports(scenario_name: str, folder: Path) -> dict[str, float]:
    """Import time [s] of each CLI command in a fresh process (``-X importtime``): what
    ``--help``, ``model``, ``synth`` and a ``run`` whose gain is cached import (``compare``'s
    is measured with its memory, below). The gains must be in the cache already."""
    commands = {"--help": ["--help"], "model": ["model", "--json"],
                "synth": ["synth", "--method", "h2", "--json"],
                "run": ["run", scenario_name, "--controller", "h2", "--out", str(folder / "run.rrd")]}
    out = {}
    for label, argv in commands.items():
        done = subprocess.run([sys.executable, "-X", "importtime", "-c",
                               "import sys; from scenarios.cli.main import main; "
                               "sys.exit(main(sys.argv[1:]))", *argv],
                              cwd=_root, capture_output=True, text=True, check=True)
        out[label] = import_seconds(done.stderr)
    return out


# ---------------------------------------------------------------------------- compare
_COMPARE = """
import contextlib, io, resource, sys
from scenarios.cli.main import main
with contextlib.redirect_stdout(io.StringIO()):
    main(["compare", sys.argv[1], "--out", sys.argv[2]])
print(resource.getrusage(resource.RUSAGE_SELF).ru_maxrss)
"""


def compare_memory(scenario_name: str, folder: Path) -> tuple[float, float, dict[str, int], float]:
    """Peak RSS [MB] and wall [s] of ``moving-slide compare`` in a fresh process, the size
    [bytes] of each recording it wrote and its import time [s] (``-X importtime``)."""
    folder.mkdir(parents=True, exist_ok=True)
    start = time.perf_counter()
    done = subprocess.run([sys.executable, "-X", "importtime", "-c", _COMPARE, scenario_name,
                           str(folder)], cwd=_root, capture_output=True, text=True, check=True)
    wall = time.perf_counter() - start
    peak_mb = int(done.stdout.split()[-1]) / 1024           # ru_maxrss is in KiB on Linux
    sizes = {p.name.split("-seed")[0].removeprefix(f"{Path(scenario_name).stem}-"): p.stat().st_size
             for p in sorted(folder.glob("*.rrd"))}
    return peak_mb, wall, sizes, import_seconds(done.stderr)


# ---------------------------------------------------------------------------- all
@contextlib.contextmanager
def private_gain_cache() -> Iterator[Path]:
    """A temporary MOVING_SLIDE_CACHE (this process and its children), restored afterwards."""
    before = os.environ.get("MOVING_SLIDE_CACHE")
    with tempfile.TemporaryDirectory(prefix="moving-slide-bench-") as folder:
        os.environ["MOVING_SLIDE_CACHE"] = os.path.join(folder, "cache")
        try:
            yield Path(folder)
        finally:
            if before is None:
                os.environ.pop("MOVING_SLIDE_CACHE", None)
            else:
                os.environ["MOVING_SLIDE_CACHE"] = before


def measure(scenario_name: str, budget: Budget) -> dict[str, object]:
    """Every number of the benchmark (see the module docstring), as JSON-ready values."""
    start = time.perf_counter()
    scenario = load_scenario(scenario_name)
    slide = MovingSlide(scenario.robot)
    info = machine()
    with private_gain_cache() as folder:
        recorded = run_one(scenario, "mpc", scenario.seed, None).log    # also the warm-up
        for name in METHODS:
            build_controller(name, scenario, slide)                      # gains into the cache
        floor = PhysicsFloor(scenario, slide, recorded)
        floors, loops = closed_loops(scenario, slide, floor, budget, folder)
        steps = step_latencies(scenario, slide, recorded, budget.samples)
        model_us = model_latency(scenario, slide, recorded, budget.samples)
        horizons = horizon_latencies(scenario, slide, recorded, budget.samples)
        synth = synthesis_timings(scenario, budget)
        norm_ms = anisotropic_norm_ms(scenario, budget.norms)
        imports = cli_imports(scenario_name, folder)
        peak_mb, compare_s, sizes, imports["compare"] = compare_memory(scenario_name, folder / "compare")
    info["load_avg_end"] = os.getloadavg()[0]
    return {
        "scenario": scenario.name, "steps": recorded.steps, "machine": info, "budget": dataclasses.asdict(budget),
        "floor_s": statistics.median(floors), "floor_replay_error_m": floor.replay_error(),
        "closed_loop": loops,
        "step_us": steps,
        "mpc_step_us": steps["mpc"],
        "mpc_step_no_linearise_us": steps["mpc (no linearise)"],
        "model_eval_us": model_us,
        "horizon_us": horizons,
        "synthesis": synth["paper"],
        "synthesis_model": synth["model"],
        "anisotropic_norm_ms": norm_ms,
        "peak_rss_mb": peak_mb, "compare_s": compare_s, "rrd_bytes": sizes,
        "cli_import_s": imports,
        "total_s": time.perf_counter() - start,
    }


def targets(r: dict) -> list[tuple[str, float, float, bool]]:
    """(what, measured, target, met) of the issue's performance targets."""
    loops, synth = r["closed_loop"], r["synthesis"]
    rows = [(f"{name} closed loop / floor", loops[name]["ratio"],
             TARGETS["mpc_ratio" if name.startswith("mpc") else "static_ratio"]) for name in CONTROLLERS]
    rows += [("MPC step median, Np = 10 [us]", r["horizon_us"][10], TARGETS["mpc_step_np10_us"]),
             ("MPC step median, Np = 100 [us]", r["horizon_us"][100], TARGETS["mpc_step_np100_us"]),
             ("(f, g, A, B) [us]", r["model_eval_us"], TARGETS["model_eval_us"])]
    rows += [(f"{m} synthesis wall, paper plant [s]", synth[m]["wall_s"], TARGETS["synthesis_wall_s"])
             for m in METHODS]
    rows += [(f"{m} synthesis iterations, paper plant", synth[m]["iterations"],
              TARGETS["synthesis_iterations"]) for m in METHODS]
    rows.append(("anisotropic norm [ms]", r["anisotropic_norm_ms"], TARGETS["anisotropic_norm_ms"]))
    return [(what, value, target, value <= target) for what, value, target in rows]


def table(r: dict) -> str:
    """The human-readable report."""
    m = r["machine"]
    lines = [f"benchmark: {r['scenario']}, {r['steps']} steps, budget {r['budget']}",
             f"machine: {m['cpu']}, {m['cores']} cores, load {m['load_avg_start']:.2f} -> "
             f"{m['load_avg_end']:.2f}; python {m['python']}, numpy {m['numpy']}, scipy {m['scipy']}, "
             f"mujoco {m['mujoco']}, pinocchio {m['pinocchio']}; BLAS threads {m['blas_threads']} "
             f"(OPENBLAS_NUM_THREADS={m['OPENBLAS_NUM_THREADS']})",
             "",
             f"physics floor (MuJoCo only, torques replayed): {r['floor_s']:.3f} s "
             f"(replay off the log by {r['floor_replay_error_m']:.1e} m)",
             f"{'controller':<12} {'loop_s':>7} {'/floor':>7} {'run_s':>7} {'+rrd_s':>7} "
             f"{'step_med_us':>12} {'step_p99_us':>12}  status"]
    for name, c in r["closed_loop"].items():
        s = r["step_us"][name]
        lines.append(f"{name:<12} {c['wall_s']:7.3f} {c['ratio']:7.2f} {c['run_s']:7.3f} "
                     f"{c['run_recorded_s']:7.3f} {s['median']:12.1f} {s['p99']:12.1f}  {c['status']}")
    nl = r["mpc_step_no_linearise_us"]
    lines += [f"mpc step without linearisation: median {nl['median']:.1f} us, p99 {nl['p99']:.1f} us; "
              f"model (f, g, A, B): {r['model_eval_us']:.1f} us",
              "MPC step (linearisation included) vs Np: "
              + ", ".join(f"{Np}: {us:.0f} us" for Np, us in r["horizon_us"].items()),
              "",
              f"{'synthesis':<12} {'paper_wall_s':>12} {'solver_s':>9} {'iter':>5} "
              f"{'model_wall_s':>12} {'solver_s':>9} {'iter':>5}"]
    for method in METHODS:
        p, q = r["synthesis"][method], r["synthesis_model"][method]
        lines.append(f"{method:<12} {p['wall_s']:12.3f} {p['solve_s']:9.4f} {p['iterations']:5d} "
                     f"{q['wall_s']:12.3f} {q['solve_s']:9.4f} {q['iterations']:5d}")
    lines += [f"anisotropic norm, 6-state closed loop: {r['anisotropic_norm_ms']:.2f} ms",
              f"compare (subprocess): peak RSS {r['peak_rss_mb']:.0f} MB, {r['compare_s']:.1f} s; .rrd "
              + ", ".join(f"{name} {size / 1024:.0f} KiB" for name, size in r["rrd_bytes"].items()),
              "CLI import time (fresh process, -X importtime): "
              + ", ".join(f"{name} {s:.2f} s" for name, s in r["cli_import_s"].items()),
              "",
              "targets:"]
    lines += [f"  {'met ' if met else 'MISS'} {what:<48} {value:10.3f} <= {target:g}"
              for what, value, target, met in targets(r)]
    lines.append(f"total {r['total_s']:.0f} s")
    return "\n".join(lines)


def main(argv: list[str] | None = None) -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--scenario", default="paper-identical", help="shipped name or .toml path")
    parser.add_argument("--quick", action="store_true", help=f"smoke-test budget {QUICK}")
    parser.add_argument("--runs", type=int, default=None, help="closed-loop runs per controller")
    parser.add_argument("--samples", type=int, default=None, help="timed calls per latency")
    parser.add_argument("--json", nargs="?", const="-", default=None, metavar="FILE",
                        help="print JSON instead of the table, or with FILE: write it there too")
    args = parser.parse_args(argv)
    budget = QUICK if args.quick else Budget()
    budget = dataclasses.replace(budget, **{k: v for k, v in (("runs", args.runs), ("samples", args.samples))
                                            if v is not None})
    result = measure(args.scenario, budget)
    if args.json not in (None, "-"):
        Path(args.json).write_text(json.dumps(result, indent=1))
    print(json.dumps(result, indent=1) if args.json == "-" else table(result))


if __name__ == "__main__":
    main()
