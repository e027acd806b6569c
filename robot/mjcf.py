"""MJCF of the Moving Slide generated from :class:`SlideParameters` (ROBOT.md modelling facts).

Open tree + one site-based ``connect`` per chain (a body-based connect would take its anchor
from qpos0). The platform carries slide-x, slide-y, hinge-z so that qpos[:3] = (x, y, psi);
every hinge has ``ref`` at its home angle, so qpos0 is the assembled home pose and joint
values are absolute crank angles / relative elbow angles as in :mod:`robot.kinematics`.
Motion is horizontal: gravity acts along -z and never enters the planar dynamics.
"""

from __future__ import annotations

import numpy as np

from robot.kinematics import CRANKS, ELBOWS, Kinematics
from robot.parameters import N_CHAINS, LinkInertia, SlideParameters
from moving_slide.errors import BadInput

SOLREF = "0.002 1"                       # 2 x timestep at 1 ms: stiff loop closures
SOLIMP = "0.9999 0.9999 0.001 0.5 2"


def build_mjcf(params: SlideParameters, timestep: float = 1e-3) -> str:
    """MJCF text; drives ``drive0..3`` in the paper's order (columns of B, eq. 40)."""
    if not 0.0 < timestep <= 0.01:
        raise BadInput(f"timestep = {timestep!r}: must lie in (0, 0.01] s")
    home = Kinematics(params).inverse_kinematics(np.zeros(3))
    chains = "\n".join(_chain(params, i, float(home[CRANKS[i]]), float(home[ELBOWS[i]])) for i in range(N_CHAINS))
    pins = "\n".join(f'        <site name="pin{i}" pos="{_v(*params.pin(i), 0)}" size="0.006"/>'
                     for i in range(N_CHAINS))
    loops = "\n".join(f'    <connect name="loop{i}" site1="tip{i}" site2="pin{i}"/>' for i in range(N_CHAINS))
    drives = "\n".join(f'    <motor name="drive{i}" joint="crank{i}" gear="1"/>' for i in range(N_CHAINS))
    return f"""<mujoco model="moving_slide">
  <compiler angle="radian" autolimits="true"/>
  <option timestep="{timestep!r}" integrator="implicitfast" gravity="0 0 -9.81">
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
{_inertial(params.platform)}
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


def _chain(params: SlideParameters, i: int, theta1: float, theta2: float) -> str:
    l1, l2 = params.crank_length, params.distal_length
    return f"""      <body name="crank{i}" pos="{_v(*params.base(i), 0)}" euler="0 0 {theta1!r}">
        <joint name="crank{i}" type="hinge" axis="0 0 1" ref="{theta1!r}"/>
{_inertial(params.crank)}
        <geom type="capsule" fromto="0 0 0 {l1!r} 0 0" size="0.008" rgba="0.8 0.3 0.2 1"/>
        <body name="distal{i}" pos="{l1!r} 0 0" euler="0 0 {theta2!r}">
          <joint name="elbow{i}" type="hinge" axis="0 0 1" ref="{theta2!r}"/>
{_inertial(params.distal)}
          <geom type="capsule" fromto="0 0 0 {l2!r} 0 0" size="0.006" rgba="0.9 0.7 0.2 1"/>
          <site name="tip{i}" pos="{l2!r} 0 0" size="0.005"/>
        </body>
      </body>"""


def _inertial(link: LinkInertia) -> str:
    return (f'        <inertial pos="{link.com!r} 0 0" mass="{link.mass!r}" '
            f'diaginertia="{_v(*link.diag)}"/>')


def _v(*xs: float) -> str:
    return " ".join(repr(float(x)) for x in xs)
