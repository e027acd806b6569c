"""``moving-slide robustness [SCENARIO ...]``: how far the simulated robot may differ from the
model — the static designs' stability boundaries in platform mass and mass_scale (predicted,
confirmed in MuJoCo) and the predictive controllers' error and torque against the platform
mass ratio (scenarios.running.robustness)."""

from __future__ import annotations

import argparse
import json
import math
from pathlib import Path
from typing import TYPE_CHECKING

from scenarios.cli.commands.common import say

if TYPE_CHECKING:  # annotations only; the work imports MuJoCo and Pinocchio: loaded when it runs
    from scenarios.running.robustness import Boundary, PredictivePoint


def register(subparsers: argparse._SubParsersAction) -> None:
    parser = subparsers.add_parser(
        "robustness", help="stability boundaries and errors against a robot that differs from the model",
        description="For each scenario (default: paper-identical paper-best): each static design's "
                    "stability boundary in platform mass and mass_scale, predicted on the mismatched "
                    "robot's averaged model and confirmed by MuJoCo runs either side; the MPCs' "
                    "error and torque against the platform mass ratio (models sdc and jacobian).")
    parser.add_argument("scenarios", nargs="*", default=["paper-identical", "paper-best"], metavar="SCENARIO")
    parser.add_argument("--no-confirm", action="store_true", help="predict only (no MuJoCo runs)")
    parser.add_argument("--json", action="store_true", help="print JSON instead of tables")
    parser.add_argument("--figure", type=Path, default=None, metavar="FILE.png",
                        help="draw the robustness figure (needs matplotlib)")
    parser.set_defaults(handler=handle)


def _limits(key: str) -> tuple[float, float]:
    from scenarios.running.robustness import PLATFORM_RANGE, SCALE_RANGE
    return PLATFORM_RANGE if key == "platform" else SCALE_RANGE


def _value(v: float | None) -> str:
    return "none" if v is None else f"{v:.3f}"


def boundaries_table(boundaries: list[Boundary], platform_mass: float) -> str:
    lines = [(f"{'weights':<16} {'design':<12} {'mismatch':<11} {'searched':>9} {'boundary':>9} "
              f"{'payload':>9}  MuJoCo either side"),
             f"{'':<16} {'':<12} {'':<11} {'to':>9} {'(radius 1)':>9} {'[kg]':>9}"]
    for b in boundaries:
        payload = "" if b.predicted is None or b.key != "platform" else f"{(b.predicted - 1) * platform_mass:+.3f}"
        runs = ", ".join(f"{v:g}: {s.split(':')[0]}" for v, s in b.confirmed.items()) or "-"
        agree = "" if not b.confirmed else ("  agrees" if b.holds else
                                            f"  DISAGREES (MuJoCo diverges at {_value(b.mujoco_edge)})")
        lines.append(f"{b.weights:<16} {b.controller:<12} {b.key:<11} {b.limit:>9g} {_value(b.predicted):>9} "
                     f"{payload:>9}  {runs}{agree}")
    return "\n".join(lines)


def predictive_table(points: list[PredictivePoint]) -> str:
    lines = [(f"{'weights':<16} {'controller':<10} {'model':<9} {'ratio':>6} {'rms e_xy':>9} {'rms u':>8} "
              f"{'max |u|':>8}  status"),
             f"{'':<16} {'':<10} {'':<9} {'':>6} {'[mm]':>9} {'[N m]':>8} {'[N m]':>8}"]
    for p in points:
        lines.append(f"{p.weights:<16} {p.controller:<10} {p.model:<9} {p.ratio:>6g} "
                     f"{p.rms_position_error * 1e3:>9.4f} {p.rms_torque:>8.4f} {p.max_abs_torque:>8.4f}  "
                     f"{p.status.split(':')[0]}")
    return "\n".join(lines)


def summary(boundaries: list[Boundary], points: list[PredictivePoint]) -> list[dict]:
    """The largest stable mismatch of each controller: [low, high] platform ratio and
    mass_scale (static: predicted boundary or the searched limit; predictive: the runs)."""
    from scenarios.running.robustness import largest_stable_ratios
    rows = []
    for b in boundaries:
        row = next((r for r in rows if (r["weights"], r["controller"]) == (b.weights, b.controller)), None)
        if row is None:
            row = {"weights": b.weights, "controller": b.controller, "platform": [None, None],
                   "mass_scale": [None, None], "by": "prediction"}
            rows.append(row)
        if b.confirmed:
            if not b.holds:
                row["by"] = "prediction; MuJoCo diverges only at " + ", ".join(
                    f"{r.mujoco_edge:.3g}" for r in boundaries if r.controller == b.controller
                    and r.weights == b.weights and r.confirmed and not r.holds and r.mujoco_edge is not None)
            elif row["by"] == "prediction":
                row["by"] = "prediction, MuJoCo-confirmed"
        row[b.key][0 if b.limit < 1.0 else 1] = b.limit if b.predicted is None else b.predicted
    groups = sorted({(p.weights, p.controller, p.model) for p in points})
    for weights, controller, model in groups:
        low, high = largest_stable_ratios([p for p in points if (p.weights, p.controller, p.model)
                                           == (weights, controller, model)])
        rows.append({"weights": weights, "controller": f"{controller} ({model})", "platform": [low, high],
                     "mass_scale": [None, None], "by": "MuJoCo runs"})
    return rows


def summary_table(rows: list[dict]) -> str:
    def span(pair) -> str:
        low, high = ("?" if v is None else f"{v:.3g}" for v in pair)
        return "-" if pair == [None, None] else f"{low} .. {high}"
    lines = [f"{'weights':<16} {'controller':<20} {'platform ratio':>15} {'mass_scale':>15}  from"]
    lines += [f"{r['weights']:<16} {r['controller']:<20} {span(r['platform']):>15} "
              f"{span(r['mass_scale']):>15}  {r['by']}"
              for r in rows]
    return "\n".join(lines)


def handle(args: argparse.Namespace) -> int:
    from controllers.mpc import MODELS
    from scenarios.definition.settings import load_scenario
    from scenarios.running.robustness import MISMATCHES, PREDICTIVE, STATIC, boundary, predictive_sweep
    scenarios = [load_scenario(name) for name in args.scenarios]
    if args.figure is not None:
        from scenarios.output.figure import check_figure_path
        check_figure_path(args.figure)
    boundaries: list[Boundary] = []
    points: list[PredictivePoint] = []
    for scenario in scenarios:
        for controller in STATIC:
            for key in MISMATCHES:
                for limit in _limits(key):
                    boundaries.append(boundary(scenario, controller, key, limit, confirm=not args.no_confirm))
                    say(f"{scenario.name} {controller} {key} -> {limit:g}: {_value(boundaries[-1].predicted)}")
        if not args.no_confirm:
            for controller in PREDICTIVE:
                for model in MODELS:
                    points += predictive_sweep(scenario, controller, model)
                    say(f"{scenario.name} {controller} ({model}): swept")
    rows = summary(boundaries, points)
    platform_mass = scenarios[0].robot.platform_mass if scenarios else math.nan
    if args.json:
        print(json.dumps({"boundaries": [b.__dict__ | {"holds": b.holds, "mujoco_edge": b.mujoco_edge}
                                         for b in boundaries],
                          "predictive": [p.__dict__ for p in points], "summary": rows}))
    else:
        print("Static gains: stability boundary (spectral radius of A + B Kx on the mismatched robot's "
              "averaged model reaches 1), MuJoCo runs at the boundary -+ 0.02")
        print(boundaries_table(boundaries, platform_mass))
        if points:
            print("\nPredictive controllers against the platform mass ratio")
            print(predictive_table(points))
        print("\nLargest stable mismatch (platform ratio: lightest .. heaviest searched)")
        print(summary_table(rows))
    if args.figure is not None:
        from scenarios.output.robustness_figure import draw_robustness
        draw_robustness(args.figure, *figure_data(scenarios, boundaries, points))
        say(f"figure: {args.figure}")
    return 0


def figure_data(scenarios, boundaries: list[Boundary], points: list[PredictivePoint]):
    import numpy as np

    from scenarios.running.robustness import MISMATCHES, radius_curves
    curves = []
    for scenario in scenarios:
        for key in MISMATCHES:
            values = np.geomspace(*_limits(key), 41)
            curves.append((scenario.name, key, values, radius_curves(scenario, key, values)))
    markers = [(b.weights, b.key, b.controller, value, status == "completed")
               for b in boundaries for value, status in b.confirmed.items()]
    sweeps = []
    for group in sorted({(p.weights, p.controller, p.model) for p in points}):
        mine = sorted((p for p in points if (p.weights, p.controller, p.model) == group), key=lambda p: p.ratio)
        sweeps.append((*group, *(np.array([getattr(p, f) for p in mine]) for f in
                                 ("ratio", "rms_position_error", "rms_torque")),
                       np.array([p.status == "completed" for p in mine])))
    return curves, markers, sweeps
