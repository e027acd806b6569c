"""The stepping loop: each Ts, read MuJoCo's state, sense it (encoders, delay), add the
measurement noise, call the controller, hold its torques over the physics substeps with the
process disturbance (eq. 1, as a wrench pulse pair, :mod:`scenarios.simulation.process`) and
the platform wrench.

The MuJoCo robot is the scenario's simulated one (:mod:`scenarios.simulation.robot`: the
``[plant]`` differences the controllers do not know, drives saturating at the torque limit);
the torque the drives applied is logged beside the commanded one. ``simulate`` is a pure
function of (scenario, controller, seed): the disturbances and the randomised robot are drawn up front
from the seed, the plant is built fresh, and nothing global is touched. It never raises for
a run that goes wrong: a divergence (non-finite state or torque, tracking error beyond the
scenario's limits, a pose near a singularity, a ``StateError`` from the model or the
controller) or a Ctrl-C ends the run early and the returned ``RunLog`` holds every step
completed so far, with ``status`` saying why. Any other exception is a bug and propagates. Floating
point overflow, an invalid operation or a division by zero in a step raises inside the loop
(``numpy.errstate``) and ends the run as diverged, naming it: a run that goes non-finite says
so in its status, and numpy's RuntimeWarnings never reach the user.
"""

from __future__ import annotations

import math
import time
from collections.abc import Callable

import numpy as np

from controllers import Controller
from moving_slide.errors import StateError
from robot import MovingSlide
from scenarios.definition.disturbances import STREAMS, draw_disturbances
from scenarios.definition.settings import Scenario
from scenarios.definition.trajectory import ReferenceSamples
from scenarios.simulation.gains import design_loop
from scenarios.simulation.process import WrenchRealisation
from scenarios.simulation.robot import Sensor, build_plant, robot_description, simulated_slide
from scenarios.simulation.runlog import RunLog


def padded_reference(reference: np.ndarray, horizon: int) -> np.ndarray:
    """The reference (N, 3) followed by ``horizon`` copies of its final pose: rows k .. k + horizon
    are step k's window r_k ... r_{k+horizon}, padded with the final pose past the end."""
    return np.concatenate((reference, np.repeat(reference[-1:], horizon, axis=0)))

PROGRESS_PERIOD = 100  # steps between two calls of simulate's progress callback
SINGULARITY_CHECK_PERIOD = 10  # steps between checks of the pose's distance to singularity


def _near_singular(slide: MovingSlide, y: np.ndarray) -> str:
    """Why the pose is unsafe ('' if it is not): out of reach or below the margin."""
    margin = slide.singularity_margin(y)  # StateError if out of reach
    if margin < slide.params.min_margin:
        return (f"pose {np.round(y, 4).tolist()} has singularity margin {margin:.3f} < "
                f"robot.min_margin = {slide.params.min_margin:g}")
    return ""


def _divergence(scenario: Scenario, x: np.ndarray, u: np.ndarray, r: np.ndarray) -> str:
    """Why the run must stop at this step, or '' if it may go on (on Python floats: a few
    scalars are cheaper there than in numpy calls)."""
    limits = scenario.limits
    state, torques = x.tolist(), u.tolist()
    if not all(map(math.isfinite, state + torques)):
        return "non-finite state or torque"
    (px, py, psi, *_), (rx, ry, rpsi) = state, r.tolist()
    position_error = math.hypot(px - rx, py - ry)
    if position_error > limits.max_position_error:
        return (f"position error {position_error:.3g} m exceeds limits.max_position_error "
                f"= {limits.max_position_error:g} m")
    angle_error = abs(psi - rpsi)
    if angle_error > limits.max_angle_error:
        return (f"angle error {angle_error:.3g} rad exceeds limits.max_angle_error "
                f"= {limits.max_angle_error:g} rad")
    torque = max(map(abs, torques))
    if torque > limits.max_torque:
        return f"torque {torque:.3g} N m exceeds limits.max_torque = {limits.max_torque:g} N m"
    return ""


def simulate(
    scenario: Scenario,
    controller: Controller,
    seed: int,
    slide: MovingSlide,
    reference: ReferenceSamples,
    progress: Callable[[int, int], None] | None = None,
) -> RunLog:
    """Run ``controller`` against the scenario's simulated robot over its reference; ``slide``
    is the controllers' (nominal) model, whose geometry the singularity check uses;
    ``progress(k, steps)`` is called every ``PROGRESS_PERIOD`` steps (the CLI shows a percentage)."""
    Ts = scenario.timing.Ts
    t = reference.t
    steps = t.size
    disturbance = scenario.disturbance
    period = scenario.trajectory.duration + Ts  # one traversal (scenario_reference)
    drawn = draw_disturbances(disturbance, t, seed, period,
                              lambda design: design_loop(scenario, design), Ts).samples
    measurement, process, wrench = (drawn[name] for name in STREAMS)
    robot = simulated_slide(scenario, seed)
    # the pulse pair acts through the simulated robot's own M_y, so that w enters it as B_xw w;
    # with a process disturbance the plant steps in halves of Ts
    realisation = (WrenchRealisation(robot, disturbance.b_xw, Ts) if disturbance.process.active
                   else None)
    plant = build_plant(scenario, robot, halves=realisation is not None)
    plant.reset(reference.y[0], reference.yd[0])
    sensor = Sensor(robot.differences, robot, Ts)
    sensor.reset(reference.y[0])
    controller.reset()
    horizon = controller.horizon
    windows = padded_reference(reference.y, horizon)

    y_log = np.full((steps, 3), np.nan)
    yd_log = np.full((steps, 3), np.nan)
    measured = np.full((steps, 6), np.nan)
    u_log = np.full((steps, 4), np.nan)
    applied = np.full((steps, 4), np.nan)
    violation = np.full(steps, np.nan)
    pulses = np.zeros((steps, 2, 3))
    extras: dict[str, list[float]] = {}
    status = "completed"
    k = 0
    start = time.perf_counter()
    try:
        with np.errstate(over="raise", invalid="raise", divide="raise"):
            for k in range(steps):
                if progress is not None and k % PROGRESS_PERIOD == 0:
                    progress(k, steps)
                y, yd = plant.state()
                x = np.concatenate((y, yd))
                x_meas = sensor.measure(plant, x) + measurement[k]
                r = windows[k:k + horizon + 1]
                u = controller.step(x_meas, r)
                y_log[k], yd_log[k], measured[k], u_log[k] = y, yd, x_meas, u
                for key, value in controller.diagnostics().items():
                    extras.setdefault(key, []).append(value)
                why = _divergence(scenario, x, u, r[0])
                if not why and k % SINGULARITY_CHECK_PERIOD == 0:
                    why = _near_singular(slide, y)
                if why:
                    status = f"diverged at t = {t[k]:.2f} s: {why}"
                    break
                if realisation is None:
                    plant.step(u, platform_wrench=wrench[k])
                else:
                    pulses[k] = realisation.wrenches(y, yd, u, process[k])
                    plant.step(u, platform_wrench=pulses[k, 0] + wrench[k])
                    plant.step(u, platform_wrench=pulses[k, 1] + wrench[k])
                applied[k] = plant.applied_torque
                violation[k] = plant.loop_violation()
            else:
                k = steps
    except KeyboardInterrupt:
        status = "interrupted"
    except FloatingPointError as error:  # the controller or the model left double precision
        status = f"diverged at t = {t[k]:.2f} s: non-finite value in the controller or model ({error})"
    except StateError as error:  # the model or controller refuses the state (non-finite,
        # out of reach, singular); any other error is a bug and propagates as one
        finite = all(np.isfinite(part).all() for part in plant.state())
        status = f"diverged at t = {t[k]:.2f} s: {error if finite else 'non-finite state'}"
    # rows 0 .. done-1 are complete; a diverged step keeps its row (state and torque that broke)
    done = k + 1 if status.startswith("diverged") and not np.isnan(u_log[k]).any() else k
    wall = time.perf_counter() - start
    if done and np.isnan(violation[done - 1]):
        violation[done - 1] = plant.loop_violation()
    return RunLog(
        scenario=scenario.name,
        controller=controller.name,
        seed=seed,
        Ts=Ts,
        t=t[:done].copy(),
        reference=reference.y[:done].copy(),
        y=y_log[:done],
        yd=yd_log[:done],
        measured=measured[:done],
        u=u_log[:done],
        disturbances={name: drawn[name][:done] for name in disturbance.active()},
        disturbance_labels={name: tuple(f"{c} [{u}]" if u else c for c, u in
                                        zip(disturbance.channels(name), disturbance.units(name)))
                            for name in disturbance.active()},
        process_wrench=pulses[:done],
        applied=applied[:done],
        torque_limit=scenario.robot.torque_limit,
        robot=robot_description(scenario, robot),
        loop_violation=violation[:done],
        marks=reference.marks,
        noise_windows=reference.noise_windows,
        status=status,
        wall_s=wall,
        extras={key: np.asarray(values[:done]) for key, values in extras.items()},
        changes=reference.changes,
    )
