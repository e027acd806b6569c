"""The disturbance streams of a scenario and their samples for one run.

Streams, each with its own channels and units:

- ``measurement``: added to the state the controller sees (the paper's noise), 6 channels
  (x, y, psi, x', y', psi') in m, m, rad, m/s, m/s, rad/s;
- ``process``: the ``w`` of eq. 1, entering the state as ``B_xw w`` (default ``B_xw = I_6``,
  so ``w`` is in the state's units per step); realised on the robot as platform wrenches
  (:mod:`scenarios.simulation.process`);
- ``wrench``: a platform wrench (Fx, Fy, Mz) in N, N, N m held over each Ts.

Every stream draws from its own generator, a child of ``numpy.random.SeedSequence(seed).spawn``
at the fixed index ``SPAWN_KEYS[stream]`` (index 1 is the randomised robot's,
``scenarios.simulation.robot.PLANT_STREAM``): switching one stream on or off, or changing its
kind, leaves the others' samples unchanged. All samples are drawn before the run (a run is a pure function of
its seed, whatever the controller does).
"""

from __future__ import annotations

from dataclasses import dataclass, field, replace

import numpy as np

from moving_slide.errors import BadInput
from scenarios.definition.disturbances.streams import LoopOf, StreamSettings, in_windows
from scenarios.definition.disturbances.white import WhiteStream

STATE_CHANNELS = ("x", "y", "psi", "vx", "vy", "vpsi")
STATE_UNITS = ("m", "m", "rad", "m/s", "m/s", "rad/s")
WRENCH_CHANNELS = ("Fx", "Fy", "Mz")
WRENCH_UNITS = ("N", "N", "N m")
STREAMS = ("measurement", "process", "wrench")
SPAWN_KEYS = {"measurement": 0, "process": 2, "wrench": 3}  # 1: the randomised robot's stream
PAPER_WINDOWS = ((2.2, 3.2), (4.2, 5.2), (6.2, 7.2))


def _no_loops(design: str) -> object:
    raise BadInput(f"a worst-case disturbance of {design!r} needs the closed loops of the "
                   "scenario's designs (run it through scenarios.simulation)")


@dataclass(frozen=True)
class Disturbances:
    """The ``[disturbance]`` table: one sub-table per stream, and ``B_xw`` (eq. 1; empty: I_6)."""

    measurement: StreamSettings = WhiteStream(std=5e-5, windows=PAPER_WINDOWS)
    process: StreamSettings = WhiteStream()
    wrench: StreamSettings = WhiteStream()
    B_xw: tuple[tuple[float, ...], ...] = ()

    def __post_init__(self) -> None:
        if self.B_xw:
            shape = (len(self.B_xw), {len(row) for row in self.B_xw})
            if shape[0] != 6 or len(shape[1]) != 1 or not next(iter(shape[1])) >= 1:
                raise BadInput(f"B_xw: must be a 6 x m_w matrix (rows of equal length >= 1), "
                               f"got {shape[0]} rows of lengths {sorted(shape[1])}")
        for name in STREAMS:
            getattr(self, name).stds(len(self.channels(name)))   # per-channel lengths
        for name in ("measurement", "wrench"):
            if getattr(self, name).kind == "worst-case":
                raise BadInput(f"{name}.kind: 'worst-case' is the worst input w of a closed loop "
                               f"T_zw (eq. 7) and belongs to the process stream only")

    @property
    def b_xw(self) -> np.ndarray:
        return np.asarray(self.B_xw, dtype=float) if self.B_xw else np.eye(6)

    def channels(self, name: str) -> tuple[str, ...]:
        if name == "measurement":
            return STATE_CHANNELS
        if name == "process":
            return STATE_CHANNELS if not self.B_xw else tuple(f"w{i + 1}" for i in range(len(self.B_xw[0])))
        return WRENCH_CHANNELS

    def units(self, name: str) -> tuple[str, ...]:
        if name == "measurement" or (name == "process" and not self.B_xw):
            return STATE_UNITS
        return WRENCH_UNITS if name == "wrench" else ("",) * len(self.channels(name))

    def active(self) -> tuple[str, ...]:
        return tuple(name for name in STREAMS if getattr(self, name).active)

    def off(self) -> Disturbances:
        """Every stream switched off (the noise-free twin), B_xw kept."""
        return replace(self, **{name: replace(getattr(self, name), std=0.0) for name in STREAMS})

    def bursts(self, duration: float, period: float) -> tuple[tuple[float, float], ...]:
        """The union of every active stream's amplified windows, sorted."""
        return tuple(sorted({w for name in STREAMS for w in getattr(self, name).bursts(duration, period)}))


@dataclass(frozen=True)
class DisturbanceSamples:
    """Samples of every stream at the run's steps: ``samples[name]`` (N, channels) in the
    stream's own units (zeros when off), ``level[name]`` (N,) its amplification."""

    samples: dict[str, np.ndarray] = field(default_factory=dict)
    level: dict[str, np.ndarray] = field(default_factory=dict)


def draw_disturbances(settings: Disturbances, t: np.ndarray, seed: int, period: float,
                      loop_of: LoopOf = _no_loops, dt: float = 1.0) -> DisturbanceSamples:
    """All streams' samples at the step times ``t`` (traversals of ``period`` s), each from its
    own child of ``SeedSequence(seed)``; ``loop_of`` gives a design's closed loop (worst case)."""
    samples, levels = {}, {}
    children = np.random.SeedSequence(seed).spawn(max(SPAWN_KEYS.values()) + 1)
    for name in STREAMS:
        child = children[SPAWN_KEYS[name]]
        stream: StreamSettings = getattr(settings, name)
        channels = len(settings.channels(name))
        level = stream.level(t, period)
        if stream.active:
            unit = stream.unit_samples(t.size, channels, np.random.default_rng(child), loop_of, dt)
            samples[name] = unit * stream.stds(channels) * level[:, None]
        else:
            samples[name] = np.zeros((t.size, channels))
        levels[name] = level
    return DisturbanceSamples(samples, levels)


__all__ = ["Disturbances", "DisturbanceSamples", "draw_disturbances", "in_windows", "STREAMS",
           "STATE_CHANNELS", "STATE_UNITS", "WRENCH_CHANNELS", "WRENCH_UNITS", "PAPER_WINDOWS"]
