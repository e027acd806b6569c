"""MuJoCo simulation of the Moving Slide: the 'real robot' the controllers drive.

Its drives can saturate as real ones do: a torque limit is MuJoCo's ``ctrlrange`` (MuJoCo clamps
the command), a torque-rate limit is applied here, once per control period (see
:meth:`MujocoPlant.step`). The torque actually applied is :attr:`MujocoPlant.applied_torque`.
"""

from __future__ import annotations

import math
import sys

import mujoco
import numpy as np

from moving_slide.checks import whole_multiple
from moving_slide.errors import BadInput
from robot.kinematics import CRANKS, as_array
from robot.mjcf import MJCF_INTEGRATORS, check_torque_limit
from robot.parameters import N_CHAINS
from robot.slide import MovingSlide

INTEGRATORS = {name: getattr(mujoco.mjtIntegrator, f"mjINT_{spelling.upper()}")
               for name, spelling in MJCF_INTEGRATORS.items()}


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

    ``integrator``: "implicitfast" (the MJCF's, docs/robot.md; without damping it is semi-implicit
    Euler, whose position response to u held over n substeps is (1 + 1/n) times the exact one,
    10 % at 10 substeps) or "rk4" (4x the cost, ~1e-9 m from the exact solution per period);
    the MJCF states it. The robot simulated is ``slide``'s: with ``slide.differences`` the
    mismatched one. ``torque_limit`` [N m] saturates each drive (``ctrlrange``),
    ``torque_rate_limit`` [N m/s] bounds each drive's change from one period to the next.

    Examples
    --------
    >>> from robot import MovingSlide, PlantDifferences
    >>> plant = MujocoPlant(MovingSlide(differences=PlantDifferences(payload_mass=0.5)),
    ...                     integrator="rk4", torque_limit=1.0)
    >>> plant.step([3.0, 0.0, 0.0, -0.5])
    >>> plant.applied_torque.tolist()
    [1.0, 0.0, 0.0, -0.5]
    """

    def __init__(self, slide: MovingSlide, control_period: float = 0.01, timestep: float = 1e-3,
                 integrator: str = "implicitfast", torque_limit: float = math.inf,
                 torque_rate_limit: float = math.inf) -> None:
        if integrator not in INTEGRATORS:
            raise BadInput(f"integrator = {integrator!r}: must be one of {sorted(INTEGRATORS)}")
        self.torque_limit = check_torque_limit(torque_limit)
        if not (isinstance(torque_rate_limit, (int, float)) and torque_rate_limit > 0.0
                and not math.isnan(torque_rate_limit)):
            raise BadInput(f"torque_rate_limit = {torque_rate_limit!r}: must lie in (0, inf] N m/s")
        self.torque_rate_limit = float(torque_rate_limit)
        substeps = whole_multiple("control_period", control_period, "timestep", timestep)
        self.slide = slide
        self.control_period = control_period
        self.nstep = int(round(substeps))
        self.model = mujoco.MjModel.from_xml_string(slide.mjcf(timestep, integrator, self.torque_limit))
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
        self._previous = np.zeros(N_CHAINS)            # the drives start without torque

    def step(self, u: np.ndarray, platform_wrench: np.ndarray | None = None) -> None:
        """Hold drive torques u (4,) [N m] and an optional external platform wrench
        (Fx, Fy, Mz) [N, N, N m] (process disturbance, ERRATA 8) for one control period.

        The drives apply u limited first in rate, to within torque_rate_limit * control_period
        of the previous period's applied torque (zero after ``reset``), then in size, by
        MuJoCo's ctrlrange; the result is held over the period (:attr:`applied_torque`)."""
        u = as_array(u, "u", (4,))
        if self.torque_rate_limit != math.inf:
            step = self.torque_rate_limit * self.control_period
            u = np.clip(u, self._previous - step, self._previous + step)
            self._previous = np.clip(u, -self.torque_limit, self.torque_limit)
        self.data.ctrl[:] = u
        # the platform's joints are slide-x, slide-y, hinge-z: their generalised forces are the wrench
        self.data.qfrc_applied[:3] = 0.0 if platform_wrench is None else as_array(
            platform_wrench, "platform_wrench", (3,))
        mujoco.mj_step(self.model, self.data, self.nstep)

    def state(self) -> tuple[np.ndarray, np.ndarray]:
        """Copies of the platform pose y (3,) and velocity yd (3,)."""
        return self.data.qpos[:3].copy(), self.data.qvel[:3].copy()

    def crank_state(self) -> tuple[np.ndarray, np.ndarray]:
        """Copies of the 4 crank angles [rad] and rates [rad/s]: what the drives' encoders see."""
        return self.data.qpos[CRANKS].copy(), self.data.qvel[CRANKS].copy()

    @property
    def applied_torque(self) -> np.ndarray:
        """Drive torques (4,) [N m] MuJoCo applied over the last period, after the limits."""
        return self.data.actuator_force.copy()

    def loop_violation(self) -> float:
        """Largest distance [m] between a distal link's tip and its platform pin, now."""
        mujoco.mj_kinematics(self.model, self.data)   # site_xpos after mj_step is a substep old
        points = self.data.site_xpos[self._tips_then_pins].tolist()
        return max(map(math.dist, points[:N_CHAINS], points[N_CHAINS:]))

    @property
    def time(self) -> float:
        return float(self.data.time)
