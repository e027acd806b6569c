"""Stochastic disturbances of a run (ERRATA 8): one interface (:class:`StreamSettings`), kinds
by name (:mod:`.registry`), the scenario's streams and their seeded samples (:mod:`.plan`)."""

from scenarios.definition.disturbances.plan import (
                                                     PAPER_WINDOWS,
                                                     STREAMS,
                                                     Disturbances,
                                                     DisturbanceSamples,
                                                     draw_disturbances,
)
from scenarios.definition.disturbances.registry import KINDS
from scenarios.definition.disturbances.streams import StreamSettings, in_windows
from scenarios.definition.disturbances.white import WhiteStream

__all__ = ["KINDS", "PAPER_WINDOWS", "STREAMS", "DisturbanceSamples", "Disturbances",
           "StreamSettings", "WhiteStream", "draw_disturbances", "in_windows"]
