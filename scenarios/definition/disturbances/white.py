"""White Gaussian noise: independent standard normal samples per channel and step."""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from scenarios.definition.disturbances.streams import LoopOf, StreamSettings


@dataclass(frozen=True)
class WhiteStream(StreamSettings):
    """``kind = "white"``: i.i.d. N(0, std^2) per channel (mean anisotropy 0)."""

    def unit_samples(self, steps: int, channels: int, rng: np.random.Generator,
                     loop_of: LoopOf, dt: float) -> np.ndarray:
        return rng.standard_normal((steps, channels))
