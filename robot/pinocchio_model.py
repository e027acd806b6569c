"""Pinocchio model of the Moving Slide's open tree, built programmatically from
:class:`SlideParameters` (the MJCF parser drops bodies and gravity, see docs/robot.md).

Joint order and meaning equal the MJCF's and :mod:`robot.kinematics`'s: q = (x, y, psi,
theta1_0, theta2_0, ..., theta1_3, theta2_3). The loops are closed in :mod:`robot.slide`.
"""

from __future__ import annotations

import numpy as np
import pinocchio as pin

from robot.differences import NO_DIFFERENCES, PlantDifferences
from robot.parameters import N_CHAINS, LinkInertia, SlideParameters


def build_model(params: SlideParameters, differences: PlantDifferences = NO_DIFFERENCES) -> pin.Model:
    """Open-tree model: platform on PX-PY-RZ, each chain RZ (crank) - RZ (elbow).

    With ``differences``, the mismatched robot's: masses and inertias scaled, the payload folded
    into the platform's inertia (its centre of mass off the platform centre if offset). Joint
    damping and friction are not in this model (f, g of eq. 36 have neither)."""
    platform = differences.platform(params)
    params = differences.scaled(params)
    model = pin.Model()
    model.gravity = pin.Motion(np.array([0.0, 0.0, -9.81, 0.0, 0.0, 0.0]))  # out of the plane
    origin = pin.SE3.Identity()
    parent = 0
    for name, joint in (("x", pin.JointModelPX()), ("y", pin.JointModelPY()), ("psi", pin.JointModelRZ())):
        parent = model.addJoint(parent, joint, origin, name)
    model.appendBodyToJoint(parent, _inertia(platform), origin)
    for i in range(N_CHAINS):
        base = pin.SE3(np.eye(3), np.array([*params.base(i), 0.0]))
        crank = model.addJoint(0, pin.JointModelRZ(), base, f"crank{i}")
        model.appendBodyToJoint(crank, _inertia(params.crank), origin)
        elbow = pin.SE3(np.eye(3), np.array([params.crank_length, 0.0, 0.0]))
        distal = model.addJoint(crank, pin.JointModelRZ(), elbow, f"elbow{i}")
        model.appendBodyToJoint(distal, _inertia(params.distal), origin)
    return model


def _inertia(link: LinkInertia) -> pin.Inertia:
    return pin.Inertia(link.mass, np.array([link.com, link.com_y, 0.0]), np.diag(link.diag))
