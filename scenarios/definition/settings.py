"""Scenario files (TOML): trajectory, disturbances, robot, plant, controller settings, timing, limits
— validated on load, every error a one-line ``ValueError`` naming the field and the allowed range.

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
import tomllib
from dataclasses import dataclass
from pathlib import Path

import numpy as np

from controllers import MPCSettings, TunedMPCSettings
from controllers.mpc import MODELS, Weight
from robot import PlantDifferences, SlideParameters
from robot.plant import INTEGRATORS
from scenarios.definition.checks import check_finite_at_least, check_positive
from scenarios.definition.disturbances import STREAMS, Disturbances
from scenarios.definition.effort import needed_torque
from scenarios.definition.tables import did_you_mean, from_table
from scenarios.definition.trajectory import STrajectory

DATA = Path(__file__).parent / "data"
CONTROLLERS = ("mpc", "mpc-tuned", "h2", "hinf", "anisotropic")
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
            raise ValueError(f"integrator: must be one of {', '.join(sorted(INTEGRATORS))}, "
                             f"got {self.integrator!r}")
        ratio = self.Ts / self.physics_step
        if ratio < 1.0 or abs(ratio - round(ratio)) > 1e-9 * ratio:
            raise ValueError(
                f"Ts = {self.Ts!r}: must be a whole multiple (>= 1) of physics_step = "
                f"{self.physics_step!r} s, got {ratio:.6g} physics steps per control period"
            )

    @property
    def substeps(self) -> int:
        return int(round(self.Ts / self.physics_step))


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
                raise ValueError(f"{name}: must be a finite number > 0 (leave it out for no limit), "
                                 f"got {value!r}")

    @property
    def parameters(self) -> SlideParameters:
        """The shared parameter set alone (what the models are built from)."""
        return SlideParameters(**{f.name: getattr(self, f.name) for f in dataclasses.fields(SlideParameters)})


@dataclass(frozen=True)
class MPCEntry:
    """Predictive controller (eqs. 9-20); Qy, Qu are square-root weights (scalar q -> q I).
    Defaults are MPCSettings' (the paper's identical settings)."""

    horizon: int = MPCSettings.horizon
    Qy: Weight = MPCSettings.Qy
    Qu: Weight = MPCSettings.Qu
    preview: bool = MPCSettings.preview  # ERRATA 10: False is the paper's r_{k+j} = r_{k+1}
    constrained: bool = MPCSettings.constrained  # the horizon's QP under robot.torque_limit / _rate_limit
    model: str = MPCSettings.model       # "sdc" (eqs. 37-38) or "jacobian" (exact, beyond the paper)

    def __post_init__(self) -> None:
        if self.model not in MODELS:
            raise ValueError(f"model: must be one of {', '.join(MODELS)}, got {self.model!r}")
        self.settings(0.01, RobotSettings(torque_limit=1.0))  # MPCSettings does the range checks

    def settings(self, Ts: float, robot: RobotSettings) -> MPCSettings:
        """The controller's settings; a constrained MPC takes the drives' limits from ``robot``."""
        def bound(value: float) -> float | None:
            return value if self.constrained and math.isfinite(value) else None
        return MPCSettings(Ts=Ts, horizon=self.horizon, Qy=self.Qy, Qu=self.Qu, preview=self.preview,
                           constrained=self.constrained, model=self.model,
                           torque_limit=bound(robot.torque_limit),
                           torque_rate_limit=bound(robot.torque_rate_limit))


@dataclass(frozen=True)
class TunedMPCEntry(MPCEntry):
    """MPC with Q_y tuned online (eqs. 21-22, ERRATA 11); Qy is the nominal weight.
    Defaults are TunedMPCSettings'."""

    Qy: float = MPCSettings.Qy
    nominal_error_std: float = 0.0  # prediction-error std giving Qy; 0: from disturbance.measurement.std
    forgetting: float = TunedMPCSettings.forgetting  # forgetting of the error covariance, (0, 1)
    q_y_min: float = TunedMPCSettings.q_y_min        # element bounds of Q_y (eq. 21)
    q_y_max: float = TunedMPCSettings.q_y_max
    weight_law: str = TunedMPCSettings.weight_law  # "sqrt": Q_y ~ C_y^(-1/2) (ERRATA 11); "eq22": ~ C_y^-1
    covariance: str = TunedMPCSettings.covariance  # "diagonal" or "full" estimate of C_y

    def __post_init__(self) -> None:
        super().__post_init__()
        check_finite_at_least("nominal_error_std", self.nominal_error_std, 0.0)
        self.tuned_settings(0.01, RobotSettings(torque_limit=1.0), 1.0)  # TunedMPCSettings checks

    def tuned_settings(self, Ts: float, robot: RobotSettings, nominal_error_std: float) -> TunedMPCSettings:
        return TunedMPCSettings(mpc=self.settings(Ts, robot), nominal_error_std=nominal_error_std,
                                forgetting=self.forgetting, q_y_min=self.q_y_min,
                                q_y_max=self.q_y_max, weight_law=self.weight_law,
                                covariance=self.covariance)


@dataclass(frozen=True)
class StaticEntry:
    """Static state feedback synthesised offline (eqs. 23-35) on the averaged model."""

    Qy: float = MPCSettings.Qy  # the paper's identical weights
    Qu: float = MPCSettings.Qu
    a: float = 0.25  # mean anisotropy level (the anisotropic design; reported for all)
    reference_lead: int = 0  # 0: u = Kx x + Kr r_k (eq. 5); 1: Kr r_{k+1}, the MPC's timing without preview

    def __post_init__(self) -> None:
        if self.reference_lead not in (0, 1):
            raise ValueError(f"reference_lead: must be 0 (r_k, eq. 5) or 1 (r_k+1, as the MPC "
                             f"without preview), got {self.reference_lead!r}")
        check_positive("Qy", self.Qy)
        check_positive("Qu", self.Qu)
        check_finite_at_least("a", self.a, 0.0)


@dataclass(frozen=True)
class ControllerSettings:
    mpc: MPCEntry = MPCEntry()
    mpc_tuned: TunedMPCEntry = TunedMPCEntry()
    h2: StaticEntry = StaticEntry()
    hinf: StaticEntry = StaticEntry()
    anisotropic: StaticEntry = StaticEntry()

    def entry(self, name: str) -> MPCEntry | StaticEntry:
        return getattr(self, name.replace("-", "_"))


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
    repeat: int = 1   # traversals of the S, forward and back alternately (long runs)
    baseline: str = ""  # a scenario this one claims to improve on (e.g. paper-best vs paper-identical)
    timing: TimingSettings = TimingSettings()
    trajectory: STrajectory = STrajectory()
    disturbance: Disturbances = Disturbances()
    robot: RobotSettings = RobotSettings()
    plant: PlantDifferences = PlantDifferences()
    controllers: ControllerSettings = ControllerSettings()
    limits: Limits = Limits()

    def __post_init__(self) -> None:
        if not self.name or self.name.strip(".") == "" or any(c in self.name for c in "/\\\0"):
            raise ValueError(f"name: must be a non-empty string without '/' or '\\' (it names the "
                             f"recordings), got {self.name!r}")
        if self.seed < 0:
            raise ValueError(f"seed: must be an integer >= 0, got {self.seed!r}")
        if self.repeat < 1:
            raise ValueError(f"repeat: must be an integer >= 1, got {self.repeat!r}")
        if self.baseline and self.baseline == self.name:
            raise ValueError(f"baseline: must name another scenario, got its own name {self.name!r}")
        if self.timing.Ts > self.trajectory.duration / 10:
            raise ValueError(f"timing.Ts = {self.timing.Ts!r}: must lie in (0, "
                             f"{self.trajectory.duration / 10:g}] s (a tenth of the trajectory)")
        steps = self.duration / self.timing.Ts
        if steps > MAX_STEPS:
            most = int(MAX_STEPS * self.timing.Ts // self.trajectory.duration)
            what, hint = ((f"repeat = {self.repeat!r}", f"repeat <= {most} here") if most else
                          ("trajectory", "shorten trajectory.motion or rest, or raise timing.Ts"))
            raise ValueError(f"{what}: the run would be {steps:.3g} control steps ({self.duration:g} s "
                             f"at Ts = {self.timing.Ts:g} s), allowed <= {MAX_STEPS:.0e} ({hint})")
        for name in STREAMS:
            stream = getattr(self.disturbance, name)
            span, what = ((self.trajectory.duration, "each traversal") if stream.every_traversal
                          else (self.duration, "the run"))
            for i, (start, end) in enumerate(stream.windows):
                if end > span + 1e-12:
                    raise ValueError(f"disturbance.{name}.windows[{i}]: [{start:g}, {end:g}] ends "
                                     f"after {what}, allowed within [0, {span:g}] s")
        if (self.controllers.mpc_tuned.nominal_error_std == 0.0
                and not self.disturbance.measurement.active):
            raise ValueError("controllers.mpc_tuned.nominal_error_std: must be > 0 when "
                             "disturbance.measurement.std is 0 (nothing to derive it from)")
        position_rows = self.disturbance.b_xw[:3].any()
        if self.disturbance.process.active and position_rows and self.timing.substeps % 2:
            raise ValueError(f"timing.physics_step = {self.timing.physics_step!r}: the process "
                             f"disturbance's position rows are realised as a wrench pulse pair over "
                             f"the two halves of Ts, which needs an even number of physics steps per "
                             f"Ts, got {self.timing.substeps}")
        try:
            self.trajectory.check_reach(self.robot)
        except ValueError as error:
            raise ValueError(f"trajectory: {error}") from None
        self._check_plant()
        self._check_drives()

    def _check_plant(self) -> None:
        """The simulated robot is physical at every extreme its randomised keys can be drawn
        to (platform mass and inertia > 0), and its sensor delay fits the run."""
        plant, params = self.plant, self.robot.parameters
        try:
            plant.check(params)
        except ValueError as error:
            raise ValueError(f"plant: {error}") from None
        for corner in itertools.product((-1.0, 1.0), repeat=len(plant.randomise)):
            drawn = {key: getattr(plant, key) * (1.0 + sign * spread)
                     for sign, (key, spread) in zip(corner, plant.randomise)}
            try:
                dataclasses.replace(plant, randomise={}, **drawn).check(params)
            except ValueError as error:
                keys = ", ".join(f"{k} = {v:g}" for k, v in drawn.items())
                raise ValueError(f"plant.randomise: {dict(plant.randomise)} can draw {keys}: {error}") from None
        longest = int(self.duration / 10 / self.timing.Ts + 1e-9)
        if plant.sensor_delay > longest:
            raise ValueError(f"plant.sensor_delay = {plant.sensor_delay!r}: {plant.sensor_delay * self.timing.Ts:g} s "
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
                where = (f"at t = {once.t[k]:.2f} s" if k < once.t.size else
                         f"{once.t[k - once.t.size]:.2f} s into the way back")
                raise ValueError(f"robot.torque_limit = {limit!r}: the reference needs {need.max():.4g} N m "
                                 f"(the simulated robot following it exactly, {where}), "
                                 f"allowed >= {need.max():.4g} N m")
        unlimited = not (math.isfinite(limit) or math.isfinite(self.robot.torque_rate_limit))
        for name in ("mpc", "mpc_tuned"):
            if self.controllers.entry(name).constrained and unlimited:
                raise ValueError(f"controllers.{name.replace('_', '-')}.constrained = true: needs "
                                 f"robot.torque_limit or robot.torque_rate_limit")

    @property
    def duration(self) -> float:
        return self.repeat * self.trajectory.duration


def scenario_from_dict(table: dict, source: str) -> Scenario:
    """A Scenario from a parsed TOML document (``source`` names it in errors)."""
    table = dict(table)
    controllers = table.get("controllers")
    if isinstance(controllers, dict):
        table["controllers"] = {key.replace("-", "_"): value for key, value in controllers.items()}
    try:
        return from_table(Scenario, table, "scenario")
    except ValueError as error:
        raise ValueError(f"{source}: {str(error).removeprefix('scenario.').removeprefix('scenario: ')}") from None


def shipped_scenarios() -> list[str]:
    return sorted(p.stem for p in DATA.glob("*.toml"))


def scenario_path(name_or_path: str) -> Path:
    """The file of a shipped scenario name, or the given path; ValueError if neither exists."""
    path = Path(name_or_path)
    if path.suffix == ".toml" or path.parent != Path("."):
        if path.is_dir():
            raise ValueError(f"scenario file {str(path)!r} is a folder, expected a .toml file")
        if not path.is_file():
            raise ValueError(f"scenario file {str(path)!r} does not exist")
        return path
    shipped = DATA / f"{name_or_path}.toml"
    if not shipped.is_file():
        names = shipped_scenarios()
        raise ValueError(f"unknown scenario {name_or_path!r}{did_you_mean(name_or_path, names)}; "
                         f"shipped: {', '.join(names)}, or give a path to a .toml file")
    return shipped


def read_scenario_table(name_or_path: str) -> dict:
    """The parsed TOML document of a scenario (shipped name or path), ``name`` filled in from
    the file name when absent; not yet validated (``scenario_from_dict`` does that)."""
    path = scenario_path(name_or_path)
    try:
        table = tomllib.loads(path.read_text(encoding="utf-8"))
    except tomllib.TOMLDecodeError as error:
        raise ValueError(f"{path}: TOML syntax error: {error}") from None
    except UnicodeDecodeError as error:
        raise ValueError(f"{path}: not a UTF-8 text file (byte {error.start}: "
                         f"{error.object[error.start]:#04x})") from None
    table.setdefault("name", path.stem)
    return table


def load_scenario(name_or_path: str) -> Scenario:
    """Load and validate a scenario by shipped name or path."""
    return scenario_from_dict(read_scenario_table(name_or_path), str(scenario_path(name_or_path)))
