"""The one parameter set of the Moving Slide: geometry and inertia of a 4-RRR pinwheel.

The paper gives no geometry (ERRATA 12); the default is the mechanism of ``docs/robot.md`` with two
values recalibrated: platform mass 2.514 -> 2.583 kg and yaw inertia 4.14e-3 -> 4.197e-3 kg m^2,
chosen so that the model averaged along the default S (scenarios.definition.trajectory) has the paper's
mean |B| of the x, y rows and of the psi row (eq. 40 with the ERRATA 1 fix); every velocity-row
entry of B is then within 3 % of the paper. Both the MJCF and the Pinocchio model are built from
this dataclass only.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

from moving_slide.checks import check_range
from moving_slide.errors import BadInput

N_CHAINS = 4
"""Chains of the pinwheel; chain i is chain 0 turned by 90 degrees * i about the centre."""


@dataclass(frozen=True)
class LinkInertia:
    """Planar rigid link: mass, centre of mass (com on the link's x axis, com_y off it), yaw
    inertia about the CoM."""

    mass: float
    com: float
    izz: float
    com_y: float = 0.0

    @property
    def diag(self) -> tuple[float, float, float]:
        """Principal inertia at the CoM: only izz acts in the plane; the in-plane axes get a
        share that keeps the 3-D inertia valid (triangle inequality) for MuJoCo."""
        return (0.6 * self.izz, 0.6 * self.izz, self.izz)


@dataclass(frozen=True)
class SlideParameters:
    """Geometry [m, deg] and inertia [kg, kg m^2] of the 4-RRR Moving Slide (docs/robot.md table)."""

    crank_length: float = 0.20          # L1, actuated link
    distal_length: float = 0.25         # L2, passive link from elbow to platform pin
    pin_radius: float = 0.06            # platform pins on this circle ...
    pin_angle_deg: float = 225.0        # ... chain 0's pin at this angle, chain i at +90 i
    base_x: float = -0.3606             # base joint of chain 0 (others turned +90 deg each)
    base_y: float = -0.0071
    crank_mass: float = 0.30            # uniform bar
    rotor_inertia: float = 2e-4         # drive rotor on the crank joint
    distal_mass: float = 0.20           # uniform bar
    platform_mass: float = 2.583        # platform with spindle (docs/robot.md: 2.514, recalibrated)
    platform_inertia: float = 4.197e-3  # yaw inertia about the centre (docs/robot.md: 4.14e-3)
    min_margin: float = 0.2             # smallest singularity margin accepted as "in reach"

    def __post_init__(self) -> None:
        for name in ("crank_length", "distal_length", "pin_radius", "crank_mass",
                     "distal_mass", "platform_mass", "platform_inertia"):
            check_range(name, getattr(self, name), 0.0, math.inf, open_low=True)
        check_range("rotor_inertia", self.rotor_inertia, 0.0, math.inf)
        check_range("min_margin", self.min_margin, 0.0, 1.0, open_low=True, open_high=True)
        for name in ("pin_angle_deg", "base_x", "base_y"):
            if not math.isfinite(getattr(self, name)):
                raise BadInput(f"{name} = {getattr(self, name)!r}: must be finite")
        reach = math.dist(self.base(0), self.pin(0))
        low, high = abs(self.crank_length - self.distal_length), self.crank_length + self.distal_length
        if not low < reach < high:
            raise BadInput(
                f"geometry cannot be assembled at the home pose: base-to-pin distance "
                f"{reach:.4f} m must lie in ({low:.4f}, {high:.4f}) m (|L1 - L2|, L1 + L2)")

    def base(self, i: int) -> tuple[float, float]:
        """Base joint of chain i in the world frame (chain 0 turned by 90 deg * i)."""
        c, s = _quarter_turn(i)
        return (c * self.base_x - s * self.base_y, s * self.base_x + c * self.base_y)

    def pin(self, i: int) -> tuple[float, float]:
        """Pin of chain i in the platform frame."""
        a = math.radians(self.pin_angle_deg + 90.0 * i)
        return (self.pin_radius * math.cos(a), self.pin_radius * math.sin(a))

    @property
    def crank(self) -> LinkInertia:
        """Crank: uniform bar plus the rotor, which turns with it about the fixed joint."""
        return LinkInertia(self.crank_mass, self.crank_length / 2,
                           self.crank_mass * self.crank_length**2 / 12 + self.rotor_inertia)

    @property
    def distal(self) -> LinkInertia:
        return LinkInertia(self.distal_mass, self.distal_length / 2,
                           self.distal_mass * self.distal_length**2 / 12)

    @property
    def platform(self) -> LinkInertia:
        return LinkInertia(self.platform_mass, 0.0, self.platform_inertia)


def _quarter_turn(i: int) -> tuple[float, float]:
    a = math.pi / 2 * i
    return (round(math.cos(a)), round(math.sin(a)))
