"""MJCF of the Moving Slide generated from :class:`SlideParameters` (docs/robot.md modelling facts).

Open tree + one site-based ``connect`` per chain (a body-based connect would take its anchor
from qpos0). The platform carries slide-x, slide-y, hinge-z so that qpos[:3] = (x, y, psi);
every hinge has ``ref`` at its home angle, so qpos0 is the assembled home pose and joint
values are absolute crank angles / relative elbow angles as in :mod:`robot.kinematics`.
Motion is horizontal: gravity acts along -z and never enters the planar dynamics.

A :class:`PlantDifferences` makes the MJCF the mismatched robot's: links' masses and inertias
scaled, the payload a body welded on the platform at its offset (MuJoCo composes the inertia,
parallel-axis theorem included; a negative payload is folded into the platform's own inertial
instead), ``damping`` / ``frictionloss`` on the joints. A torque limit becomes the drives'
``ctrlrange`` with ``ctrllimited``: MuJoCo clamps the commanded torque as a saturating drive.
With no differences, no limit and the default integrator the text is the nominal robot's.
"""

from __future__ import annotations

import math

import numpy as np

from moving_slide.errors import BadInput
from robot.differences import NO_DIFFERENCES, PlantDifferences
from robot.kinematics import CRANKS, ELBOWS, Kinematics
from robot.parameters import N_CHAINS, LinkInertia, SlideParameters

SOLREF = "0.002 1"                       # 2 x timestep at 1 ms: stiff loop closures
SOLIMP = "0.9999 0.9999 0.001 0.5 2"
MJCF_INTEGRATORS = {"implicitfast": "implicitfast", "rk4": "RK4"}
"""The plant's integrator names and how the MJCF's ``<option integrator>`` spells them."""


def build_mjcf(params: SlideParameters, timestep: float = 1e-3,
               differences: PlantDifferences = NO_DIFFERENCES, integrator: str = "implicitfast",
               torque_limit: float = math.inf) -> str:
    """MJCF text; drives ``drive0..3`` in the paper's order (columns of B, eq. 40).

    ``differences``: the simulated robot's (see module docstring); ``integrator``: the one the
    plant steps with ("implicitfast" or "rk4"), stated in ``<option>``; ``torque_limit``
    [N m, inf: none]: each drive's ``ctrlrange`` [-limit, limit].

    Examples
    --------
    >>> xml = build_mjcf(SlideParameters(), integrator="rk4", torque_limit=2.0,
    ...                  differences=PlantDifferences(payload_mass=0.5, payload_offset=(0.01, 0.0)))
    >>> 'integrator="RK4"' in xml and 'ctrlrange="-2.0 2.0"' in xml and 'name="payload"' in xml
    True
    """
    if not 0.0 < timestep <= 0.01:
        raise BadInput(f"timestep = {timestep!r}: must lie in (0, 0.01] s")
    if integrator not in MJCF_INTEGRATORS:
        raise BadInput(f"integrator = {integrator!r}: must be one of {sorted(MJCF_INTEGRATORS)}")
    check_torque_limit(torque_limit)
    differences.check(params)           # names the key that makes the robot non-physical
    home = Kinematics(params).inverse_kinematics(np.zeros(3))
    scaled = differences.scaled(params)
    chains = "\n".join(_chain(scaled, differences, i, float(home[CRANKS[i]]), float(home[ELBOWS[i]]))
                       for i in range(N_CHAINS))
    pins = "\n".join(f'        <site name="pin{i}" pos="{_v(*params.pin(i), 0)}" size="0.006"/>'
                     for i in range(N_CHAINS))
    loops = "\n".join(f'    <connect name="loop{i}" site1="tip{i}" site2="pin{i}"/>' for i in range(N_CHAINS))
    limited = "" if torque_limit == math.inf else f' ctrllimited="true" ctrlrange="{_v(-torque_limit, torque_limit)}"'
    drives = "\n".join(f'    <motor name="drive{i}" joint="crank{i}" gear="1"{limited}/>' for i in range(N_CHAINS))
    if differences.payload_is_body:
        platform = f"{_inertial(scaled.platform)}\n{_payload(differences)}"
    else:                               # no payload, or a negative one: one inertial, folded
        platform = _inertial(differences.platform(params))
    return f"""<mujoco model="moving_slide">
  <compiler angle="radian" autolimits="true"/>
  <option timestep="{timestep!r}" integrator="{MJCF_INTEGRATORS[integrator]}" gravity="0 0 -9.81">
    <flag contact="disable"/>
  </option>
  <default>
    <equality solref="{SOLREF}" solimp="{SOLIMP}"/>
    <geom contype="0" conaffinity="0" density="0"/>
  </default>
  <worldbody>
    <light pos="0 0 1.5" dir="0 0 -1"/>
    <geom name="floor" type="plane" size="0.6 0.6 0.01" pos="0 0 -0.05" rgba="0.85 0.85 0.85 1"/>
    <body name="frame">
      <body name="platform">
        <joint name="x" type="slide" axis="1 0 0"/>
        <joint name="y" type="slide" axis="0 1 0"/>
        <joint name="psi" type="hinge" axis="0 0 1"/>
{platform}
        <geom type="cylinder" size="{params.pin_radius!r} 0.01" pos="0 0 0.03" rgba="0.2 0.4 0.8 1"/>
{pins}
      </body>
{chains}
    </body>
  </worldbody>
  <equality>
{loops}
  </equality>
  <actuator>
{drives}
  </actuator>
</mujoco>
"""


def check_torque_limit(torque_limit: float) -> float:
    """The drives' torque limit [N m] if it lies in (0, inf] (inf: none), else ValueError."""
    if not (isinstance(torque_limit, (int, float)) and torque_limit > 0.0 and not math.isnan(torque_limit)):
        raise BadInput(f"torque_limit = {torque_limit!r}: must lie in (0, inf] N m")
    return float(torque_limit)


def _chain(params: SlideParameters, differences: PlantDifferences, i: int, theta1: float, theta2: float) -> str:
    l1, l2 = params.crank_length, params.distal_length
    crank = _attributes(damping=differences.joint_damping, frictionloss=differences.joint_friction)
    if differences.joint_friction:      # as stiff as the loops: MuJoCo's default lets a held joint creep
        crank += f' solreffriction="{SOLREF}" solimpfriction="{SOLIMP}"'
    elbow = _attributes(damping=differences.passive_damping)
    return f"""      <body name="crank{i}" pos="{_v(*params.base(i), 0)}" euler="0 0 {theta1!r}">
        <joint name="crank{i}" type="hinge" axis="0 0 1" ref="{theta1!r}"{crank}/>
{_inertial(params.crank)}
        <geom type="capsule" fromto="0 0 0 {l1!r} 0 0" size="0.008" rgba="0.8 0.3 0.2 1"/>
        <body name="distal{i}" pos="{l1!r} 0 0" euler="0 0 {theta2!r}">
          <joint name="elbow{i}" type="hinge" axis="0 0 1" ref="{theta2!r}"{elbow}/>
{_inertial(params.distal)}
          <geom type="capsule" fromto="0 0 0 {l2!r} 0 0" size="0.006" rgba="0.9 0.7 0.2 1"/>
          <site name="tip{i}" pos="{l2!r} 0 0" size="0.005"/>
        </body>
      </body>"""


def _attributes(**values: float) -> str:
    """` name="value"` for each non-zero value (zero: MuJoCo's default, left out)."""
    return "".join(f' {name}="{value!r}"' for name, value in values.items() if value != 0.0)


def _inertial(link: LinkInertia, indent: str = "        ") -> str:
    com_y = "0" if link.com_y == 0.0 else repr(link.com_y)
    return (f'{indent}<inertial pos="{link.com!r} {com_y} 0" mass="{link.mass!r}" '
            f'diaginertia="{_v(*link.diag)}"/>')


def _payload(differences: PlantDifferences) -> str:
    """The payload: a body without joints (welded) on the platform at its offset."""
    link = LinkInertia(differences.payload_mass, 0.0, differences.payload_inertia)
    return (f'        <body name="payload" pos="{_v(*differences.payload_offset, 0)}">\n'
            f'{_inertial(link, indent="          ")}\n'
            f'        </body>')


def _v(*xs: float) -> str:
    return " ".join(repr(float(x)) for x in xs)
