"""Reference integrators of the nominal model y'' = f + g u (eq. 36) and a tracking law, for the plant tests."""

from __future__ import annotations

import mujoco
import numpy as np
import pinocchio as pin


def semi_implicit_euler(slide, y, yd, u, period, h):
    """MuJoCo's Euler / implicitfast without damping: v += h a(q, v); q += h v."""
    q, v = y.copy(), yd.copy()
    for _ in range(int(round(period / h))):
        f, g = slide.dynamics(q, v)
        v = v + h * (f + g @ u)
        q = q + h * v
    return q, v


def rk4(slide, y, yd, u, period, steps, power=None):
    """Classic RK4 of (y, y', W) with W the work of the drives, dW/dt = u . theta1'."""
    def rate(x):
        f, g = slide.dynamics(x[:3], x[3:6])
        work = 0.0 if power is None else power(x[:3], x[3:6], u)
        return np.r_[x[3:6], f + g @ u, work]
    x, h = np.r_[y, yd, 0.0], period / steps
    for _ in range(steps):
        k1 = rate(x)
        k2 = rate(x + h / 2 * k1)
        k3 = rate(x + h / 2 * k2)
        k4 = rate(x + h * k3)
        x = x + h / 6 * (k1 + 2 * k2 + 2 * k3 + k4)
    return x[:3], x[3:6], x[6]


def computed_torque(slide, y, yd, r, rd, rdd, kp=400.0, kd=40.0):
    """Realistic drive torques: u = g^+ (r'' + Kd (r' - y') + Kp (r - y) - f), g^+ minimum-norm."""
    f, g = slide.dynamics(y, yd)
    return np.linalg.pinv(g) @ (rdd + kd * (rd - yd) + kp * (r - y) - f)


def joint_space_errors(slide, plant, states, seed):
    """Largest |M_pinocchio - M_mujoco| and |bias_pinocchio - qfrc_bias| over the poses of
    ``states`` with random joint velocities (the open tree, loops not closed)."""
    m, d = plant.model, plant.data
    rng = np.random.default_rng(seed)
    worst_mass = worst_bias = 0.0
    for y, _ in states:
        q, v = slide.inverse_kinematics(y), rng.normal(size=m.nv)
        d.qpos[:], d.qvel[:] = q, v
        mujoco.mj_forward(m, d)
        full = np.zeros((m.nv, m.nv))
        mujoco.mj_fullM(m, d, full)
        mass = pin.crba(slide.model, slide.data, q)
        worst_mass = max(worst_mass, np.abs(np.triu(mass) + np.triu(mass, 1).T - full).max())
        bias = pin.rnea(slide.model, slide.data, q, v, np.zeros(m.nv))
        worst_bias = max(worst_bias, np.abs(bias - d.qfrc_bias).max())
    return worst_mass, worst_bias
