"""One disturbance stream's settings, shared by every kind: per-channel std, windows of
amplification (optionally repeating at each traversal of the reference).

A stream is one source of randomness of a run (measurement noise, the process disturbance
``w`` of eq. 1, a platform wrench, ...). Its samples are ``unit_k * std * level(t_k)``:
``unit`` is the kind's unit-power sequence (``E unit_k^2 = 1`` per channel for white noise,
``E |unit_k|^2 = m`` for a coloured one), ``std`` the per-channel standard deviation in the
stream's own units, ``level`` the amplification inside the windows (the paper: ten times in
2.2-3.2, 4.2-5.2, 6.2-7.2 s, ERRATA 8).
"""

from __future__ import annotations

import math
from collections.abc import Callable, Sequence
from dataclasses import dataclass
from typing import ClassVar

import numpy as np

from moving_slide.checks import check_finite_at_least
from moving_slide.errors import BadInput
from scenarios.definition.checks import check_windows

Std = float | tuple[float, ...]
LoopOf = Callable[[str], object]
"""The context a kind may need: design name -> its closed loop T_zw (a synthesis StateSpace),
supplied by the simulation layer (only the worst-case kind asks)."""


def in_windows(t: np.ndarray, windows: Sequence[tuple[float, float]]) -> np.ndarray:
    """Which times lie in one of the half-open windows [start, end) (to 1e-9 s rounding)."""
    inside = np.zeros(t.shape, dtype=bool)
    for start, end in windows:
        inside |= (t >= start - 1e-9) & (t < end - 1e-9)
    return inside


@dataclass(frozen=True)
class StreamSettings:
    """Settings every kind shares. ``std``: one number (every channel alike) or one per
    channel; 0 switches the stream off. ``every_traversal``: the windows are times within
    each traversal of the S and repeat at every one (runs with ``repeat > 1``)."""

    kind: str = "white"
    std: Std = 0.0
    amplification: float = 10.0
    windows: tuple[tuple[float, float], ...] = ()
    every_traversal: bool = False

    scalar_std_only: ClassVar[bool] = False  # a coloured kind: a per-channel std would change its anisotropy

    @classmethod
    def table_class(cls, table: object, where: str) -> type[StreamSettings]:
        """The class a TOML table of this field builds: chosen by its ``kind`` (tables.py)."""
        from scenarios.definition.disturbances.registry import stream_class
        return stream_class(table, where)

    def __post_init__(self) -> None:
        own = type(self).__dataclass_fields__["kind"].default
        if self.kind != own:
            raise BadInput(f"kind: {type(self).__name__} is kind {own!r}, got {self.kind!r}")
        stds = (self.std,) if isinstance(self.std, (int, float)) else self.std
        for i, value in enumerate(stds):
            where = "std" if isinstance(self.std, (int, float)) else f"std[{i}]"
            check_finite_at_least(where, value, 0.0)
        if self.scalar_std_only and not isinstance(self.std, (int, float)):
            raise BadInput(f"std: kind {self.kind!r} takes one std for all channels (a "
                           f"per-channel std would change its mean anisotropy), got {list(self.std)}")
        check_finite_at_least("amplification", self.amplification, 1.0)
        check_windows("windows", self.windows)

    @property
    def active(self) -> bool:
        stds = (self.std,) if isinstance(self.std, (int, float)) else self.std
        return any(value > 0.0 for value in stds)

    def stds(self, channels: int) -> np.ndarray:
        """The std of each of ``channels`` channels; BadInput if a list has another length."""
        if isinstance(self.std, (int, float)):
            return np.full(channels, float(self.std))
        if len(self.std) != channels:
            raise BadInput(f"std: must be one number or {channels} (one per channel), got "
                           f"{len(self.std)}")
        return np.asarray(self.std, dtype=float)

    def bursts(self, duration: float, period: float) -> tuple[tuple[float, float], ...]:
        """The amplified windows of a run of ``duration`` s whose traversals last ``period`` s."""
        if self.amplification == 1.0 or not self.active:
            return ()
        if not self.every_traversal:
            return self.windows
        count = max(1, math.ceil(duration / period - 1e-9))
        return tuple((start + i * period, end + i * period)
                     for i in range(count) for start, end in self.windows)

    def level(self, t: np.ndarray, period: float) -> np.ndarray:
        """Std multiplier at times ``t``: ``amplification`` inside a window, 1 outside."""
        windows = self.bursts(float(t[-1]) + period if t.size else 0.0, period)
        return np.where(in_windows(t, windows), self.amplification, 1.0)

    def unit_samples(self, steps: int, channels: int, rng: np.random.Generator,
                     loop_of: LoopOf, dt: float) -> np.ndarray:
        """(steps, channels) unit-power samples of this kind, all drawn from ``rng``."""
        raise NotImplementedError(f"kind {self.kind!r} draws no samples")
