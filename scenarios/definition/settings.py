"""Scenario files (TOML): trajectory, disturbances, robot, plant, controller settings, timing, limits
— validated on load, every error a one-line ``BadInput`` naming the field and the allowed range.

``[robot]`` is what the MuJoCo robot and every controller share (geometry, inertia, the drives'
``torque_limit`` and ``torque_rate_limit``); ``[plant]`` is what the MuJoCo robot has and the
controllers do not know (:class:`robot.PlantDifferences`: payload, mass scale, damping,
friction, sensor delay, encoder resolution, randomised spreads). Defaults: no difference.

A scenario is a frozen dataclass tree; ``load_scenario`` accepts a shipped name
(``scenarios/definition/data/NAME.toml``) or a path. Field names in the files are the dataclass field
names; ``mpc-tuned`` may be written with a hyphen.
"""

from __future__ import annotations

import dataclasses
import itertools
import math
from dataclasses import dataclass, field, make_dataclass
from pathlib import Path

import numpy as np

from controllers.registry import CONTROLLERS as REGISTERED
from moving_slide.checks import check_positive, whole_multiple
from moving_slide.errors import BadInput
from robot import PlantDifferences, SlideParameters
from robot.mjcf import MJCF_INTEGRATORS as INTEGRATORS
from scenarios.definition.budget import check_run_budget, check_substeps
from scenarios.definition.disturbances import STREAMS, Disturbances
from scenarios.definition.effort import needed_torque
from scenarios.definition.files import check_input_file, check_name, read_toml
from scenarios.definition.tables import did_you_mean, from_table
from scenarios.definition.trajectory import STrajectory, Trajectory, trajectory_from_table

DATA = Path(__file__).parent / "data"
CONTROLLERS = tuple(REGISTERED)  # the registered controllers' names, in order
MAX_STEPS = 2_000_000  # control steps of one run: ~2 KB each while recording, ~4 GB in all


@dataclass(frozen=True)
class TimingSettings:
    """Control period and physics.

    The integrator defaults to RK4: with implicitfast (semi-implicit Euler without damping) a
    torque held over n substeps moves the platform (1 + 1/n) times as far as the exact
    solution does, 10 % at n = 10, which pushes the lightly damped pole (-0.92) of the
    high-gain 'best' static designs out of the unit circle. RK4 lands 2e-10 m from the exact
    solution at about 3.6 times the cost of a physics step.
    """

    Ts: float = 0.01             # control period [s]
    physics_step: float = 0.001  # MuJoCo timestep [s]; Ts must be a whole multiple of it
    integrator: str = "rk4"      # MuJoCo integrator: rk4 or implicitfast

    def __post_init__(self) -> None:
        check_positive("Ts", self.Ts)
        check_positive("physics_step", self.physics_step)
        if self.integrator not in INTEGRATORS:
            raise BadInput(f"integrator: must be one of {', '.join(sorted(INTEGRATORS))}, "
                             f"got {self.integrator!r}")
        check_substeps(self.Ts, self.physics_step, self.Ts / self.physics_step)
        whole_multiple("Ts", self.Ts, "physics_step", self.physics_step)

    @property
    def substeps(self) -> int:
        return whole_multiple("Ts", self.Ts, "physics_step", self.physics_step)


@dataclass(frozen=True)
class RobotSettings(SlideParameters):
    """``[robot]``: the parameter set the MuJoCo robot and the controllers share, and the
    drives' limits, known to both: ``torque_limit`` [N m] saturates each drive (MuJoCo's
    ctrlrange, the static gains' clip, the constrained MPC's box), ``torque_rate_limit``
    [N m/s] bounds each drive's change per second. Left out: no limit."""

    torque_limit: float = math.inf
    torque_rate_limit: float = math.inf

    def __post_init__(self) -> None:
        super().__post_init__()
        for name in ("torque_limit", "torque_rate_limit"):
            value = getattr(self, name)
            if not (value > 0.0):   # inf is the default (no limit); the reader refuses a written inf
                raise BadInput(f"{name}: must be a finite number > 0 (leave it out for no limit), "
                                 f"got {value!r}")

    @property
    def parameters(self) -> SlideParameters:
        """The shared parameter set alone (what the models are built from)."""
        return SlideParameters(**{f.name: getattr(self, f.name) for f in dataclasses.fields(SlideParameters)})


def _controller_settings() -> type:
    """``ControllerSettings``: one field per registered controller (``mpc-tuned`` as
    ``mpc_tuned``), typed by its settings section, defaulting to that section's defaults."""
    sections = {name: entry.settings_type() for name, entry in REGISTERED.items()}
    fields = [(name.replace("-", "_"), section, field(default=section()))
              for name, section in sections.items()]

    def entry(self, name: str):
        """The settings section of controller ``name``."""
        return getattr(self, name.replace("-", "_"))

    return make_dataclass("ControllerSettings", fields, frozen=True,
                          namespace={"entry": entry, "__module__": __name__,
                                     "__doc__": "The [controllers.NAME] sections, one per "
                                                "registered controller (controllers.registry)."})


ControllerSettings = _controller_settings()


@dataclass(frozen=True)
class Limits:
    """A run that crosses one of these has diverged and stops."""

    max_position_error: float = 0.02  # |(x, y) - r| [m]
    max_angle_error: float = 0.2      # |psi - r_psi| [rad]
    max_torque: float = 50.0          # any drive [N m]

    def __post_init__(self) -> None:
        check_positive("max_position_error", self.max_position_error)
        check_positive("max_angle_error", self.max_angle_error)
        check_positive("max_torque", self.max_torque)


@dataclass(frozen=True)
class Scenario:
    name: str
    description: str = ""
    seed: int = 0
    repeat: int = 1   # traversals of the trajectory, forward and back alternately (long runs)
    baseline: str = ""  # a scenario this one claims to improve on (e.g. paper-best vs paper-identical)
    timing: TimingSettings = TimingSettings()
    trajectory: Trajectory = STrajectory()  # any kind of scenarios.definition.trajectory.KINDS
    disturbance: Disturbances = Disturbances()
    robot: RobotSettings = RobotSettings()
    plant: PlantDifferences = PlantDifferences()
    controllers: ControllerSettings = ControllerSettings()
    limits: Limits = Limits()

    def __post_init__(self) -> None:
        # the controllers' settings sample at the scenario's period: a section's Ts is timing.Ts
        object.__setattr__(self, "controllers", _resolved_sections(self.controllers, self.timing.Ts, self.robot))
        check_name("name", self.name)
        if self.seed < 0:
            raise BadInput(f"seed: must be an integer >= 0, got {self.seed!r}")
        if self.repeat < 1:
            raise BadInput(f"repeat: must be an integer >= 1, got {self.repeat!r}")
        if self.baseline and self.baseline == self.name:
            raise BadInput(f"baseline: must name another scenario, got its own name {self.name!r}")
        if self.timing.Ts > self.trajectory.duration / 10:
            raise BadInput(f"timing.Ts = {self.timing.Ts!r}: must lie in (0, "
                             f"{self.trajectory.duration / 10:g}] s (a tenth of the trajectory)")
        steps = self.duration / self.timing.Ts
        if steps > MAX_STEPS:
            most = int(MAX_STEPS * self.timing.Ts // self.trajectory.duration)
            what, hint = ((f"repeat = {self.repeat!r}", f"repeat <= {most} here") if most else
                          ("trajectory", "shorten trajectory.motion or rest, or raise timing.Ts"))
            raise BadInput(f"{what}: the run would be {steps:.3g} control steps ({self.duration:g} s "
                             f"at Ts = {self.timing.Ts:g} s), allowed <= {MAX_STEPS:.0e} ({hint})")
        check_run_budget(steps, self.timing.substeps,
                         max(self.controllers.mpc.horizon, self.controllers.mpc_tuned.horizon))
        for name in STREAMS:
            stream = getattr(self.disturbance, name)
            span, what = ((self.trajectory.duration, "each traversal") if stream.every_traversal
                          else (self.duration, "the run"))
            for i, (start, end) in enumerate(stream.windows):
                if end > span + 1e-12:
                    raise BadInput(f"disturbance.{name}.windows[{i}]: [{start:g}, {end:g}] ends "
                                   f"after {what}, allowed within [0, {span:g}] s")
        position_rows = self.disturbance.b_xw[:3].any()
        if self.disturbance.process.active and position_rows and self.timing.substeps % 2:
            raise BadInput(f"timing.physics_step = {self.timing.physics_step!r}: the process "
                           f"disturbance's position rows are realised as a wrench pulse pair over "
                           f"the two halves of Ts, which needs an even number of physics steps per "
                           f"Ts, got {self.timing.substeps}")
        try:
            self.trajectory.check_period(self.timing.Ts)
            self.trajectory.check_reach(self.robot.parameters)
        except ValueError as error:
            raise BadInput(f"trajectory: {error}") from None
        self._check_plant()
        self._check_drives()

    def _check_plant(self) -> None:
        """The simulated robot is physical at every extreme its randomised keys can be drawn
        to (platform mass and inertia > 0), and its sensor delay fits the run."""
        plant, params = self.plant, self.robot.parameters
        try:
            plant.check(params)
        except ValueError as error:
            raise BadInput(f"plant: {error}") from None
        for corner in itertools.product((-1.0, 1.0), repeat=len(plant.randomise)):
            drawn = {key: getattr(plant, key) * (1.0 + sign * spread)
                     for sign, (key, spread) in zip(corner, plant.randomise)}
            try:
                dataclasses.replace(plant, randomise={}, **drawn).check(params)
            except ValueError as error:
                keys = ", ".join(f"{k} = {v:g}" for k, v in drawn.items())
                raise BadInput(f"plant.randomise: {dict(plant.randomise)} can draw {keys}: {error}") from None
        longest = int(self.duration / 10 / self.timing.Ts + 1e-9)
        if plant.sensor_delay > longest:
            raise BadInput(f"plant.sensor_delay = {plant.sensor_delay!r}: {plant.sensor_delay * self.timing.Ts:g} s "
                             f"of delay, allowed <= {longest} control periods (a tenth of the run)")

    def _check_drives(self) -> None:
        """A torque limit the reference needs more than, or a constrained MPC without limits."""
        limit = self.robot.torque_limit
        if math.isfinite(limit):
            once = self.trajectory.sample(self.timing.Ts)
            back = dataclasses.replace(once, y=once.y[::-1], yd=-once.yd[::-1], ydd=once.ydd[::-1])
            need = np.concatenate([needed_torque(self.robot.parameters, self.plant, samples)
                                   for samples in ((once, back) if self.repeat > 1 else (once,))])
            if limit < need.max():
                k = int(np.argmax(need))
                back_k = k - once.t.size  # the way back is the traversal reversed in time
                where = (self.trajectory.where(once.t[k], once.y[k]) if k < once.t.size else
                         f"{once.t[back_k]:.2f} s into the way back, i.e. "
                         f"{self.trajectory.where(once.t[-1] - once.t[back_k], back.y[back_k])}")
                raise BadInput(f"robot.torque_limit = {limit!r}: the reference needs {need.max():.4g} N m "
                                 f"(the simulated robot following it exactly, {where}), "
                                 f"allowed >= {need.max():.4g} N m")
        unlimited = not (math.isfinite(limit) or math.isfinite(self.robot.torque_rate_limit))
        for name in ("mpc", "mpc_tuned"):
            if self.controllers.entry(name).constrained and unlimited:
                raise BadInput(f"controllers.{name.replace('_', '-')}.constrained = true: needs "
                                 f"robot.torque_limit or robot.torque_rate_limit")

    @property
    def duration(self) -> float:
        return self.repeat * self.trajectory.duration


def _resolved_sections(controllers, Ts: float, robot: RobotSettings):
    """``controllers`` with every section's fields marked ``from = "timing.Ts"`` set to Ts, and
    those marked ``from = "robot.torque_limit"`` / ``"robot.torque_rate_limit"`` set from the
    robot's drives (``None`` where the robot has no such limit) in sections that are
    ``constrained``: the limits are known to the robot and the controllers alike, written once."""
    sources = {"timing.Ts": Ts,
               "robot.torque_limit": robot.torque_limit if math.isfinite(robot.torque_limit) else None,
               "robot.torque_rate_limit": (robot.torque_rate_limit if math.isfinite(robot.torque_rate_limit)
                                           else None)}
    changes = {}
    for entry in dataclasses.fields(controllers):
        section = getattr(controllers, entry.name)
        values = {f.name: sources[f.metadata["from"]] for f in dataclasses.fields(section)
                  if f.metadata.get("from") in sources
                  and (f.metadata["from"] == "timing.Ts" or getattr(section, "constrained", False))}
        if any(getattr(section, name) != value for name, value in values.items()):
            changes[entry.name] = dataclasses.replace(section, **values)
    return dataclasses.replace(controllers, **changes) if changes else controllers


def scenario_from_dict(table: dict, source: str, folder: Path = Path(".")) -> Scenario:
    """A Scenario from a parsed TOML document (``source`` names it in errors; files it names,
    such as a CSV trajectory, are relative to ``folder``)."""
    table = dict(table)
    try:
        if isinstance(table.get("trajectory"), dict):
            table["trajectory"] = trajectory_from_table(table["trajectory"], "scenario.trajectory", folder)
        return from_table(Scenario, table, "scenario")
    except ValueError as error:
        raise BadInput(f"{source}: {str(error).removeprefix('scenario.').removeprefix('scenario: ')}") from None


def shipped_scenarios() -> list[str]:
    return sorted(p.stem for p in DATA.glob("*.toml"))


def scenario_path(name_or_path: str) -> Path:
    """The file of a shipped scenario name, or the given path; ValueError if neither exists."""
    path = Path(name_or_path)
    if path.suffix == ".toml" or path.parent != Path("."):
        return check_input_file("scenario file", path)
    shipped = DATA / f"{name_or_path}.toml"
    if not shipped.is_file():
        names = shipped_scenarios()
        raise BadInput(f"unknown scenario {name_or_path!r}{did_you_mean(name_or_path, names)}; "
                         f"shipped: {', '.join(names)}, or give a path to a .toml file")
    return shipped


def read_scenario_table(name_or_path: str) -> dict:
    """The parsed TOML document of a scenario (shipped name or path), ``name`` filled in from
    the file name when absent; not yet validated (``scenario_from_dict`` does that)."""
    path = scenario_path(name_or_path)
    table = read_toml("scenario file", path)
    table.setdefault("name", path.stem)
    return table


def load_scenario(name_or_path: str) -> Scenario:
    """Load and validate a scenario by shipped name or path.

    Parameters
    ----------
    name_or_path : str
        A shipped scenario ("paper-identical", "paper-best") or the path of a ``.toml`` file
        (copy a shipped one from ``scenarios/definition/data/`` and edit it).

    Returns
    -------
    Scenario
        Frozen; ``dataclasses.replace`` gives a changed copy (validated again).

    Raises
    ------
    BadInput
        A file that does not parse, or any field outside its allowed range (the message
        names the file, the field, the value and the range).

    Examples
    --------
    >>> import dataclasses
    >>> scenario = load_scenario("paper-identical")
    >>> scenario.timing.Ts, scenario.controllers.mpc.horizon, scenario.controllers.h2.Qy
    (0.01, 10, 0.05)
    >>> disturbance = scenario.disturbance
    >>> pushed = dataclasses.replace(scenario, name="pushed", disturbance=dataclasses.replace(
    ...     disturbance, process=dataclasses.replace(disturbance.process, std=0.01)))
    >>> pushed.disturbance.process.std, pushed.disturbance.measurement.std
    (0.01, 5e-05)
    """
    path = scenario_path(name_or_path)
    return scenario_from_dict(read_scenario_table(name_or_path), str(path), path.parent)
