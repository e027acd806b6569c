"""``moving-slide synth``: H2, H-infinity or anisotropic state-feedback gains, or a gamma(a)
sweep."""

from __future__ import annotations

import argparse
from typing import TYPE_CHECKING

from moving_slide.errors import BadInput
from synthesis.plant import GeneralisedPlant, paper_plant
from synthesis.registry import METHODS

if TYPE_CHECKING:
    from synthesis.result import SynthesisResult

PLANTS = ["paper", "model"]
DEFAULT_SCENARIO = "paper-identical"


def _levels(text: str) -> list[float]:
    try:
        return [float(part) for part in text.split(",") if part.strip()]
    except ValueError:
        raise argparse.ArgumentTypeError(f"--sweep-a: comma-separated numbers, got {text!r}") \
            from None


def register(subparsers: argparse._SubParsersAction) -> None:
    parser = subparsers.add_parser(
        "synth", help="design a state-feedback gain (H2, H-infinity, anisotropic)",
        description="State-feedback synthesis on the generalised plant (eqs. 1-3, 13): prints "
                    "gamma, the gains Kx, Kr = -Kx E and the closed loop's norms.")
    parser.add_argument("--method", choices=list(METHODS), default="anisotropic",
                        help="; ".join(f"{name}: {m.summary}" for name, m in METHODS.items()))
    parser.add_argument("--a", type=float, default=0.25,
                        help="mean anisotropy level (design level, or the level of the "
                             "reported anisotropic norm for h2/hinf); default 0.25")
    add_plant_arguments(parser)
    parser.add_argument("--sweep-a", type=_levels, default=None, metavar="A1,A2,...",
                        help="anisotropic designs at these levels instead of one design")
    parser.add_argument("--json", action="store_true", help="machine-readable output")
    parser.set_defaults(handler=run)


def add_plant_arguments(parser: argparse.ArgumentParser) -> None:
    """--qy, --qu, --plant, --scenario: the generalised plant of :func:`plant_from_args`."""
    parser.add_argument("--qy", type=float, default=0.05, help="Qy = qy I (eq. 13)")
    parser.add_argument("--qu", type=float, default=1e-4, help="Qu = qu I (eq. 13)")
    parser.add_argument("--plant", choices=PLANTS, default="paper",
                        help="paper: eqs. 39-41 with the ERRATA 1 fix; model: our robot's "
                             "model averaged along the S of --scenario")
    parser.add_argument("--scenario", default=None, metavar="SCENARIO",
                        help="with --plant model: the scenario whose S, robot and Ts give the "
                             f"averaged model (default {DEFAULT_SCENARIO}); refused with --plant paper")


def plant_from_args(args: argparse.Namespace) -> GeneralisedPlant:
    """The plant selected by --plant with the weights --qy, --qu."""
    if args.plant == "paper":
        if args.scenario is not None:
            raise BadInput(f"--scenario {args.scenario!r}: has no effect with --plant paper (the "
                             "paper's eqs. 39-41); use --plant model to design on a scenario's robot")
        return paper_plant(qy=args.qy, qu=args.qu)
    if args.plant == "model":
        from scenarios.definition.settings import load_scenario
        from scenarios.simulation.gains import model_plant
        return model_plant(load_scenario(args.scenario or DEFAULT_SCENARIO), args.qy, args.qu)
    raise BadInput(f"--plant: must be one of {PLANTS}, got {args.plant!r}")


def _summary(result: SynthesisResult) -> str:
    def matrix(M) -> str:
        return "\n".join("    " + " ".join(f"{v:12.5g}" for v in row) for row in M)
    n = result.norms
    return "\n".join([
        f"method {result.method}   a = {result.a:g}   gamma = {result.gamma:.8g}   "
        f"status {result.status}",
        f"iterations {result.iterations}   solver {result.solve_s:.3f} s   "
        f"wall {result.wall_s:.3f} s",
        f"closed loop: ||T||_2 = {n['h2']:.8g}   ||T||_inf = {n['hinf']:.8g}   "
        f"||T||_a = {n['anisotropic']:.8g} (a = {result.a:g})",
        "Kx =", matrix(result.Kx), "Kr =", matrix(result.Kr)])


def _echo(args: argparse.Namespace) -> dict:
    """The inputs of a design, as the JSON output repeats them."""
    echo = {"plant": args.plant, "qy": args.qy, "qu": args.qu, "a": args.a}
    if args.plant == "model":
        echo["scenario"] = args.scenario or DEFAULT_SCENARIO
    return echo


def run(args: argparse.Namespace) -> int:
    from scenarios.output.strict_json import dumps
    from synthesis.statefbk import design  # here, not at import: cvxpy, which --help needs not
    from synthesis.sweep import sweep
    plant = plant_from_args(args)
    if args.sweep_a is not None:
        result = sweep(plant, args.sweep_a)
        print(dumps({**_echo(args), "levels": result.rows()}) if args.json else result.table())
        return 0
    result = design(plant, args.method, args.a)
    if args.json:
        keys = ("method", "a", "gamma", "status", "iterations", "solve_s", "wall_s", "Kx", "Kr", "norms")
        full = result.as_dict()
        print(dumps({**_echo(args), **{key: full[key] for key in keys}}))
    else:
        print(_summary(result))
    return 0
