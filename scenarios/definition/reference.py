"""The reference of a whole run: the scenario's trajectory sampled at Ts, traversed
``repeat`` times, forward and back alternately (a rest-to-rest motion played backwards is
again one, so long runs keep moving without a jump), with the events the metrics need in run
time: the segment changes of every traversal and the amplified windows of the disturbances
(each stream's, repeated at every traversal where it says so)."""

from __future__ import annotations

import numpy as np

from scenarios.definition.settings import Scenario
from scenarios.definition.trajectory import ReferenceSamples


def _bursts(scenario: Scenario, t: np.ndarray) -> tuple[tuple[float, float], ...]:
    """Every active stream's amplified windows over the run (steps ``t``)."""
    Ts = scenario.timing.Ts
    return scenario.disturbance.bursts(float(t[-1]) + Ts, scenario.trajectory.duration + Ts)


def scenario_reference(scenario: Scenario) -> ReferenceSamples:
    once = scenario.trajectory.sample(scenario.timing.Ts)
    if scenario.repeat == 1:
        return ReferenceSamples(once.t, once.y, once.yd, once.ydd, once.marks, once.path,
                                once.changes, _bursts(scenario, once.t))
    end = once.t[-1]
    backward = ReferenceSamples(
        t=once.t, y=once.y[::-1], yd=-once.yd[::-1], ydd=once.ydd[::-1],
        marks=tuple((end - t, label) for t, label in reversed(once.marks)), path=once.path,
        changes=tuple(end - t for t in reversed(once.changes)),
    )
    legs = [once if i % 2 == 0 else backward for i in range(scenario.repeat)]
    period = end + scenario.timing.Ts  # each leg starts one step after the previous ends
    offsets = [i * period for i in range(scenario.repeat)]
    t = np.concatenate([leg.t + off for leg, off in zip(legs, offsets)])
    return ReferenceSamples(
        t=t,
        y=np.concatenate([leg.y for leg in legs]),
        yd=np.concatenate([leg.yd for leg in legs]),
        ydd=np.concatenate([leg.ydd for leg in legs]),
        marks=tuple((t + off, label) for leg, off in zip(legs, offsets) for t, label in leg.marks),
        path=once.path,
        changes=tuple(t + off for leg, off in zip(legs, offsets) for t in leg.changes),
        noise_windows=_bursts(scenario, t),
    )
