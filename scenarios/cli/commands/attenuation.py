"""``moving-slide attenuation``: the three static designs on the linear plant, driven by a
chosen disturbance; their power gains (RMS z / RMS w, 95 % CI) beside their norms, or the
power gain against the worst-case level a (``--sweep-a``, with a figure).

A thin command over :mod:`synthesis.attenuation`; the gains come through the disk cache
(:func:`scenarios.simulation.gains.cached_design`).
"""

from __future__ import annotations

import argparse
import json
from pathlib import Path
from typing import TYPE_CHECKING

from moving_slide.errors import BadInput
from scenarios.cli.commands.common import naming
from scenarios.cli.commands.synth import _levels, add_plant_arguments, plant_from_args

if TYPE_CHECKING:
    from synthesis.attenuation import Comparison

DESIGN_FIELDS = ("power_gain", "power_gain_ci95", "h2_norm", "hinf_norm", "anisotropic_norm")


def register(subparsers: argparse._SubParsersAction) -> None:
    parser = subparsers.add_parser(
        "attenuation", help="power gains of the H2, H-infinity and anisotropic loops under a disturbance",
        description="Designs the three static gains (through the cache) and drives each linear "
                    "closed loop T_zw (eq. 7) with the chosen disturbance: white, anisotropic:LEVEL "
                    "(a random shape of that mean anisotropy) or worst-case:DESIGN (that loop's "
                    "worst case at level --a).")
    add_plant_arguments(parser)
    parser.add_argument("--a", type=float, default=0.25,
                        help="level of the anisotropic design and of a worst case (default 0.25)")
    parser.add_argument("--disturbance", default="white", metavar="KIND",
                        help="white, anisotropic:LEVEL or worst-case:DESIGN (default white)")
    parser.add_argument("--steps", type=int, default=200_000, metavar="N",
                        help="samples of the disturbance (default 2e5)")
    parser.add_argument("--seed", type=int, default=0, help="seed of the disturbance (default 0)")
    parser.add_argument("--sweep-a", type=_levels, default=None, metavar="A1,A2,...",
                        help="each design's power gain under its own worst case at these levels, "
                             "with the norm curves")
    parser.add_argument("--figure", type=Path, default=None, metavar="FILE.png",
                        help="with --sweep-a: draw power gain against a (needs matplotlib)")
    parser.add_argument("--json", action="store_true", help="machine-readable output")
    parser.set_defaults(handler=run)


def comparison_json(comparison: Comparison) -> dict:
    """The command's JSON: disturbance kind, exact and estimated mean anisotropy; per design
    its power gain with CI and its three norms (anisotropic at the disturbance's level)."""
    from scenarios.output.report import finite_or_none
    summary = comparison.disturbance
    return finite_or_none({
        "disturbance": {"kind": summary.kind, "mean_anisotropy": summary.mean_anisotropy,
                        "estimated_mean_anisotropy": summary.estimated_mean_anisotropy},
        "designs": {name: {key: getattr(result, key) for key in DESIGN_FIELDS}
                    for name, result in comparison.designs.items()}})


def _table(comparison: Comparison, spec: str) -> str:
    d = comparison.disturbance
    lines = [f"disturbance {spec}: mean anisotropy {d.mean_anisotropy:.6g} (estimated "
             f"{d.estimated_mean_anisotropy:.4g}), {d.n_samples} samples, seed {d.seed}",
             f"{'design':<12} {'power gain':>10}  {'95 % CI':>19}  {'||T||_2':>9} {'||T||_inf':>9} "
             f"{'||T||_a':>9}"]
    for name, r in comparison.designs.items():
        lo, hi = r.power_gain_ci95
        lines.append(f"{name:<12} {r.power_gain:10.5f}  [{lo:.5f}, {hi:.5f}]  {r.h2_norm:9.5f} "
                     f"{r.hinf_norm:9.5f} {r.anisotropic_norm:9.5f}")
    lines.append(f"smallest power gain: {comparison.best()}")
    return "\n".join(lines)


def run(args: argparse.Namespace) -> int:
    # here, not at import: --help needs neither the robot model nor the synthesis
    from scenarios.output.report import finite_or_none
    from scenarios.simulation.gains import cached_design
    from synthesis.attenuation import DESIGNS, compare_designs, sweep_worst_case
    if args.steps < 1000:
        raise BadInput(f"--steps: must be an integer >= 1000, got {args.steps}")
    if args.seed < 0:
        raise BadInput(f"--seed: must be an integer >= 0, got {args.seed}")
    if args.figure is not None:
        if args.sweep_a is None:
            raise BadInput("--figure: needs --sweep-a (the figure is power gain against a)")
        from scenarios.output.figure import check_figure_path
        with naming("--figure"):
            check_figure_path(args.figure)
    plant = plant_from_args(args)
    gains = {name: cached_design(plant, name, args.a).Kx for name in DESIGNS}
    if args.sweep_a is not None:
        result = sweep_worst_case(plant, args.sweep_a, args.a, args.steps, args.seed, gains)
        rows = [{key: row[key] for key in ("a", "worst_case_of", "design", *DESIGN_FIELDS)}
                for row in result.rows()]
        if args.json:
            print(json.dumps(finite_or_none({"rows": rows, "curve_levels": list(result.curve_levels),
                                             "curves": {k: list(v) for k, v in result.curves.items()}})))
        else:
            for row in rows:
                if row["design"] == row["worst_case_of"]:
                    print(f"a = {row['a']:<6g} {row['design']:<12} under its own worst case: power gain "
                          f"{row['power_gain']:.5f}, ||T||_a {row['anisotropic_norm']:.5f}")
        if args.figure is not None:
            from scenarios.output.figure import draw_attenuation
            draw_attenuation(args.figure, result)
        return 0
    comparison = compare_designs(plant, args.disturbance, args.a, args.steps, args.seed, gains)
    print(json.dumps(comparison_json(comparison)) if args.json else _table(comparison, args.disturbance))
    return 0
