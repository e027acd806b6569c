"""The reference of a whole run: the scenario's trajectory sampled at Ts, traversed
``repeat`` times, forward and back alternately (a rest-to-rest motion played backwards is
again one, so long runs keep moving without a jump), with the events the metrics need in run
time: the segment changes of every traversal and the noise windows."""

from __future__ import annotations

import numpy as np

from scenarios.definition.settings import Scenario
from scenarios.definition.trajectory import ReferenceSamples


def scenario_reference(scenario: Scenario) -> ReferenceSamples:
    once = scenario.trajectory.sample(scenario.timing.Ts)
    windows = scenario.noise.windows
    if scenario.repeat == 1:
        return ReferenceSamples(once.t, once.y, once.yd, once.ydd, once.marks, once.path,
                                once.changes, windows)
    end = once.t[-1]
    backward = ReferenceSamples(
        t=once.t, y=once.y[::-1], yd=-once.yd[::-1], ydd=once.ydd[::-1],
        marks=tuple((end - t, label) for t, label in reversed(once.marks)), path=once.path,
        changes=tuple(end - t for t in reversed(once.changes)),
    )
    legs = [once if i % 2 == 0 else backward for i in range(scenario.repeat)]
    period = end + scenario.timing.Ts  # each leg starts one step after the previous ends
    offsets = [i * period for i in range(scenario.repeat)]
    return ReferenceSamples(
        t=np.concatenate([leg.t + off for leg, off in zip(legs, offsets)]),
        y=np.concatenate([leg.y for leg in legs]),
        yd=np.concatenate([leg.yd for leg in legs]),
        ydd=np.concatenate([leg.ydd for leg in legs]),
        marks=tuple((t + off, label) for leg, off in zip(legs, offsets) for t, label in leg.marks),
        path=once.path,
        changes=tuple(t + off for leg, off in zip(legs, offsets) for t in leg.changes),
        noise_windows=windows,
    )
