"""What the simulated robot has and the controllers' model does not know (issue 11).

``SlideParameters`` is shared by the MuJoCo robot and every controller's model; a
:class:`PlantDifferences` is applied on top of it for the MuJoCo robot (and for the model of
the mismatched robot, :class:`robot.MovingSlide` with ``differences=``) only. The default is
"no difference": with it every builder produces exactly the nominal robot.
"""

from __future__ import annotations

import dataclasses
from collections.abc import Mapping
from dataclasses import dataclass

import numpy as np

from moving_slide.checks import check_range
from moving_slide.errors import BadInput
from robot.parameters import LinkInertia, SlideParameters

RANDOMISABLE = ("payload_mass", "payload_inertia", "mass_scale", "joint_damping", "joint_friction",
                "passive_damping")
"""Keys ``randomise`` may spread (the others are whole periods, a resolution or a position)."""

_SCALED = ("crank_mass", "rotor_inertia", "distal_mass", "platform_mass", "platform_inertia")
"""Every link's mass and inertia in ``SlideParameters``: what ``mass_scale`` multiplies."""


@dataclass(frozen=True)
class PlantDifferences:
    """Differences of the MuJoCo robot from the model the controllers use (defaults: none).

    ``payload_mass`` [kg] and ``payload_inertia`` [kg m^2, yaw, about the payload's own centre]
    are added on the platform at ``payload_offset`` ([x, y] m, platform frame); negative values
    take mass off (a platform lighter than modelled) as long as the platform keeps a positive
    mass and inertia (:meth:`check`). ``mass_scale`` multiplies every link's mass and inertia
    (not the payload's). ``joint_damping`` [N m s/rad] and ``joint_friction`` [N m] act on the
    actuated crank joints (MuJoCo ``damping``, ``frictionloss``), ``passive_damping``
    [N m s/rad] on the passive elbow joints (the platform pins are loop closures, without a
    joint of their own). ``sensor_delay`` [whole control periods] and ``encoder_resolution``
    [rad, None: exact angles] are used by :mod:`robot.sensing`. ``randomise`` maps keys of
    :data:`RANDOMISABLE` to relative spreads in [0, 1) that :meth:`randomised` draws (a mapping
    or (key, spread) pairs; kept as sorted pairs).

    Examples
    --------
    >>> import numpy as np
    >>> d = PlantDifferences(payload_mass=1.0, randomise={"payload_mass": 0.2})
    >>> 0.8 <= d.randomised(np.random.default_rng(0)).payload_mass <= 1.2
    True
    """

    payload_mass: float = 0.0
    payload_inertia: float = 0.0
    payload_offset: tuple[float, float] = (0.0, 0.0)
    mass_scale: float = 1.0
    joint_damping: float = 0.0
    joint_friction: float = 0.0
    passive_damping: float = 0.0
    sensor_delay: int = 0
    encoder_resolution: float | None = None
    randomise: Mapping[str, float] | tuple[tuple[str, float], ...] = ()

    def __post_init__(self) -> None:
        check_range("payload_mass", self.payload_mass, -100.0, 100.0)
        check_range("payload_inertia", self.payload_inertia, -1.0, 1.0)
        offset = tuple(self.payload_offset)
        if len(offset) != 2:
            raise BadInput(f"payload_offset = {self.payload_offset!r}: must be [x, y] (2 values) in m")
        for name, value in zip(("payload_offset[0]", "payload_offset[1]"), offset):
            check_range(name, value, -0.5, 0.5)
        object.__setattr__(self, "payload_offset", tuple(float(v) for v in offset))
        check_range("mass_scale", self.mass_scale, 0.0, 10.0, open_low=True)
        for name in ("joint_damping", "joint_friction", "passive_damping"):
            check_range(name, getattr(self, name), 0.0, 100.0)
        if isinstance(self.sensor_delay, bool) or not isinstance(self.sensor_delay, (int, np.integer)):
            raise BadInput(f"sensor_delay = {self.sensor_delay!r}: must be a whole number of control "  # noqa: TRY004
                             f"periods in [0, 100]")
        check_range("sensor_delay", self.sensor_delay, 0, 100)
        if self.encoder_resolution is not None:
            check_range("encoder_resolution", self.encoder_resolution, 0.0, 0.1, open_low=True)
        try:
            table = dict(self.randomise)
        except (TypeError, ValueError):
            raise BadInput(f"randomise = {self.randomise!r}: must be a table of key = spread") from None
        for key, spread in table.items():
            if isinstance(spread, bool) or not isinstance(spread, (int, float)):
                raise BadInput(f"randomise.{key} = {spread!r}: must be a number in [0.0, 1.0)")  # noqa: TRY004
            if key not in RANDOMISABLE:
                raise BadInput(f"randomise key {key!r}: must be one of {list(RANDOMISABLE)}")
            check_range(f"randomise.{key}", spread, 0.0, 1.0, open_high=True)
        # stored as sorted (key, spread) pairs: hashable, picklable (runs go to worker processes)
        object.__setattr__(self, "randomise", tuple(sorted((k, float(v)) for k, v in table.items())))

    @property
    def is_none(self) -> bool:
        """Whether this is "no difference" (then every builder makes the nominal robot)."""
        return self == PlantDifferences()

    def randomised(self, rng: np.random.Generator) -> PlantDifferences:
        """The differences with each key of ``randomise`` drawn as value * (1 + spread * U(-1, 1)),
        keys in sorted order from ``rng`` (the caller's per-seed stream); ``randomise`` of the
        result is empty. A spread below 1 keeps each value's sign; a zero value stays zero."""
        drawn = {key: getattr(self, key) * (1.0 + spread * rng.uniform(-1.0, 1.0))
                 for key, spread in self.randomise}
        return dataclasses.replace(self, randomise=(), **drawn)

    def scaled(self, params: SlideParameters) -> SlideParameters:
        """``params`` with every link's mass and inertia times ``mass_scale`` (the payload aside)."""
        if self.mass_scale == 1.0:
            return params
        return dataclasses.replace(params, **{name: getattr(params, name) * self.mass_scale
                                              for name in _SCALED})

    @property
    def payload_is_body(self) -> bool:
        """Whether the payload is a body of its own (mass and inertia >= 0) that MuJoCo welds on
        the platform; a negative payload can only be folded into the platform's inertia."""
        return self.payload_mass > 0.0 and self.payload_inertia >= 0.0

    def platform(self, params: SlideParameters) -> LinkInertia:
        """The platform (scaled) with the payload folded in: total mass, centre of mass
        (com, com_y) in the platform frame and yaw inertia about that centre (parallel-axis
        theorem). ValueError naming the key if its mass or inertia is not positive."""
        base = self.scaled(params).platform
        if self.payload_mass == 0.0 and self.payload_inertia == 0.0:
            return base
        mass = base.mass + self.payload_mass
        if not mass > 0.0:
            raise BadInput(f"payload_mass = {self.payload_mass!r}: the platform's mass would be "
                             f"{base.mass:g} + {self.payload_mass:g} = {mass:g} kg, must be > 0")
        ox, oy = self.payload_offset
        cx, cy = self.payload_mass * ox / mass, self.payload_mass * oy / mass
        # yaw inertia about the platform centre, then moved to the combined centre of mass
        izz = (base.izz + self.payload_inertia + self.payload_mass * (ox * ox + oy * oy)
               - mass * (cx * cx + cy * cy))
        if not izz > 0.0:
            raise BadInput(f"payload_inertia = {self.payload_inertia!r}: the platform's yaw inertia "
                             f"about its centre of mass would be {izz:g} kg m^2, must be > 0")
        return LinkInertia(mass, cx, izz, cy)

    def check(self, params: SlideParameters) -> None:
        """ValueError naming the key if the robot with these differences is not physical."""
        self.platform(params)


NO_DIFFERENCES = PlantDifferences()

