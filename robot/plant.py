"""MuJoCo simulation of the Moving Slide: the 'real robot' the controllers drive."""

from __future__ import annotations

import math
import sys

import mujoco
import numpy as np

from robot.kinematics import as_array
from robot.parameters import N_CHAINS
from robot.slide import MovingSlide
from moving_slide.errors import BadInput


INTEGRATORS = {"implicitfast": mujoco.mjtIntegrator.mjINT_IMPLICITFAST,
               "rk4": mujoco.mjtIntegrator.mjINT_RK4}


_WARNED: set[str] = set()


def _warning_to_stderr(message: str) -> None:
    """MuJoCo's own warnings (an unstable step) go to stderr, each kind once: by default it
    prints every one on stdout, into the CLI's JSON, and appends it to MUJOCO_LOG.TXT in the
    working folder."""
    kind = message.split(" at DOF")[0].split(" Time =")[0].strip()
    if kind not in _WARNED:
        _WARNED.add(kind)
        print(f"MuJoCo: {message.strip()}", file=sys.stderr)


mujoco.set_mju_user_warning(_warning_to_stderr)


class MujocoPlant:
    """MuJoCo model of ``slide`` stepped at ``timestep``; u is held for one ``control_period``.

    ``integrator``: "implicitfast" (the MJCF's, ROBOT.md; without damping it is semi-implicit
    Euler, whose position response to u held over n substeps is (1 + 1/n) times the exact one,
    10 % at 10 substeps) or "rk4" (4x the cost, ~1e-9 m from the exact solution per period).
    """

    def __init__(self, slide: MovingSlide, control_period: float = 0.01, timestep: float = 1e-3,
                 integrator: str = "implicitfast") -> None:
        if integrator not in INTEGRATORS:
            raise BadInput(f"integrator = {integrator!r}: must be one of {sorted(INTEGRATORS)}")
        substeps = control_period / timestep
        if not (math.isfinite(substeps) and substeps >= 1 and abs(substeps - round(substeps)) < 1e-9):
            raise BadInput(f"control_period = {control_period!r} s must be a positive whole multiple "
                             f"of timestep = {timestep!r} s")
        self.slide = slide
        self.control_period = control_period
        self.nstep = int(round(substeps))
        self.model = mujoco.MjModel.from_xml_string(slide.mjcf(timestep))
        self.model.opt.integrator = INTEGRATORS[integrator]
        # an unstable step must show as a non-finite state, not be silently reset to qpos0
        self.model.opt.disableflags |= mujoco.mjtDisableBit.mjDSBL_AUTORESET
        self.data = mujoco.MjData(self.model)
        tips = [self.model.site(f"tip{i}").id for i in range(N_CHAINS)]
        pins = [self.model.site(f"pin{i}").id for i in range(N_CHAINS)]
        self._tips_then_pins = np.array(tips + pins)
        self.reset(np.zeros(3), np.zeros(3))

    def reset(self, y: np.ndarray, yd: np.ndarray) -> None:
        """Assemble the robot at pose y with platform velocity yd (joints from IK, q' = S y')."""
        d = self.data
        mujoco.mj_resetData(self.model, d)
        d.qpos[:] = self.slide.inverse_kinematics(as_array(y, "y", (3,)))
        d.qvel[:] = self.slide.joint_velocities(y, as_array(yd, "yd", (3,)))
        mujoco.mj_forward(self.model, d)

    def step(self, u: np.ndarray, platform_wrench: np.ndarray | None = None) -> None:
        """Hold drive torques u (4,) [N m] and an optional external platform wrench
        (Fx, Fy, Mz) [N, N, N m] (process disturbance, ERRATA 8) for one control period."""
        self.data.ctrl[:] = as_array(u, "u", (4,))
        # the platform's joints are slide-x, slide-y, hinge-z: their generalised forces are the wrench
        self.data.qfrc_applied[:3] = 0.0 if platform_wrench is None else as_array(
            platform_wrench, "platform_wrench", (3,))
        mujoco.mj_step(self.model, self.data, self.nstep)

    def state(self) -> tuple[np.ndarray, np.ndarray]:
        """Copies of the platform pose y (3,) and velocity yd (3,)."""
        return self.data.qpos[:3].copy(), self.data.qvel[:3].copy()

    def loop_violation(self) -> float:
        """Largest distance [m] between a distal link's tip and its platform pin, now."""
        mujoco.mj_kinematics(self.model, self.data)   # site_xpos after mj_step is a substep old
        points = self.data.site_xpos[self._tips_then_pins].tolist()
        return max(map(math.dist, points[:N_CHAINS], points[N_CHAINS:]))

    @property
    def time(self) -> float:
        return float(self.data.time)
