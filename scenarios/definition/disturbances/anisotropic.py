"""A coloured disturbance of prescribed mean anisotropy: white noise through a stable
shaping filter solved for that level (``synthesis.shaping.anisotropic_filter``), its
spectral shape a random all-pole model drawn from the stream's own generator."""

from __future__ import annotations

from dataclasses import dataclass
from typing import ClassVar

import numpy as np

from moving_slide.checks import check_finite_at_least
from moving_slide.errors import BadInput
from scenarios.definition.disturbances.streams import LoopOf, StreamSettings


@dataclass(frozen=True)
class AnisotropicStream(StreamSettings):
    """``kind = "anisotropic"``: mean anisotropy ``mean_anisotropy`` (0 is white), random
    all-pole shape of order ``order``; unit power scaled by the scalar ``std``."""

    kind: str = "anisotropic"
    mean_anisotropy: float = 0.0
    order: int = 2

    scalar_std_only: ClassVar[bool] = True

    def __post_init__(self) -> None:
        super().__post_init__()
        check_finite_at_least("mean_anisotropy", self.mean_anisotropy, 0.0)
        if self.order < 1:
            raise BadInput(f"order: must be an integer >= 1, got {self.order!r}")

    def shaping_filter(self, channels: int, rng: np.random.Generator, dt: float):
        from synthesis.shaping import anisotropic_filter
        return anisotropic_filter(self.mean_anisotropy, channels, rng=rng, order=self.order, dt=dt)

    def unit_samples(self, steps: int, channels: int, rng: np.random.Generator,
                     loop_of: LoopOf, dt: float) -> np.ndarray:
        from synthesis.sampling import sample
        return sample(self.shaping_filter(channels, rng, dt).filter, steps, rng)
