"""The memory and time budget of one run, and the bounds on every size and time field that
follow from it: a scenario that would need more is refused on load, in one line that names
the field, the bound and the budget.

Costs measured on the reference machine (one core, ``OPENBLAS_NUM_THREADS=1``):

- a MuJoCo RK4 physics step of the robot: ~PHYSICS_STEP_S (42-48 us);
- an MPC step of horizon Np: ~MPC_STEP_S_PER_NP3 * Np^3 (dense normal equations of the
  3 Np predicted outputs: 0.07 s at Np = 400, 0.34 s at Np = 800), holding
  ~MPC_MATRICES * (3 Np)^2 doubles.
"""

from __future__ import annotations

import math

from moving_slide.errors import BadInput

MEMORY_BUDGET_BYTES = 4 * 2 ** 30  # one run: at most 4 GiB
TIME_BUDGET_S = 3600.0             # one run: at most an hour of estimated compute
PHYSICS_STEP_S = 4.5e-5
MPC_STEP_S_PER_NP3 = 1.2e-9
MPC_MATRICES = 2


def _budget() -> str:
    return (f"the budget of one run is {TIME_BUDGET_S:g} s of compute and "
            f"{MEMORY_BUDGET_BYTES / 2 ** 30:g} GiB of memory (scenarios.definition.budget)")


def max_horizon() -> int:
    """The largest MPC horizon whose matrices fit the memory budget."""
    return int(math.sqrt(MEMORY_BUDGET_BYTES / (8 * MPC_MATRICES)) / 3)


def check_substeps(Ts: float, physics_step: float, ratio: float) -> None:
    """Physics steps per control period: one control period may not exceed the time budget
    (checked before the ratio is rounded, so 5e-324 is a message, not an OverflowError)."""
    most = TIME_BUDGET_S / PHYSICS_STEP_S
    if not ratio <= most:
        raise BadInput(f"physics_step = {physics_step!r}: Ts / physics_step = {ratio:.3g} physics "
                         f"steps per control period, allowed <= {most:.3g}, physics_step >= "
                         f"{Ts / most:.3g} s here ({_budget()})")


def estimated_run_s(steps: float, substeps: int, horizon: int) -> float:
    """Estimated compute of a run: physics plus the costliest controller (the MPC)."""
    return steps * (substeps * PHYSICS_STEP_S + MPC_STEP_S_PER_NP3 * horizon ** 3)


def check_run_budget(steps: float, substeps: int, horizon: int) -> None:
    """ValueError if a run of ``steps`` control steps, ``substeps`` physics steps each, with an
    MPC of ``horizon``, would exceed the memory or the time budget."""
    if horizon > max_horizon():
        raise BadInput(f"controllers.mpc.horizon = {horizon}: allowed <= {max_horizon()} "
                         f"(its matrices would take {MPC_MATRICES * 8 * (3 * horizon) ** 2 / 2 ** 30:.3g} "
                         f"GiB; {_budget()})")
    estimate = estimated_run_s(steps, substeps, horizon)
    if estimate > TIME_BUDGET_S:
        raise BadInput(f"the run would take about {estimate:.3g} s ({steps:.3g} control steps x "
                         f"({substeps} physics steps + an MPC of horizon {horizon})), allowed <= "
                         f"{TIME_BUDGET_S:g} s: lower controllers.mpc.horizon, raise "
                         f"timing.physics_step or shorten the run ({_budget()})")
