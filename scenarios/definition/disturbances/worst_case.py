"""The worst-case disturbance of a design at level a: white noise through the worst-case
shaping filter of that design's closed loop T_zw (THEORY, the Riccati method;
``synthesis.shaping.worst_case_disturbance``). Its mean anisotropy is a and its power gain
through that loop is the loop's anisotropic norm."""

from __future__ import annotations

from dataclasses import dataclass
from typing import ClassVar

import numpy as np

from moving_slide.checks import check_finite_at_least
from moving_slide.errors import BadInput
from scenarios.definition.disturbances.streams import LoopOf, StreamSettings

DESIGNS = ("h2", "hinf", "anisotropic")


@dataclass(frozen=True)
class WorstCaseStream(StreamSettings):
    """``kind = "worst-case"``: the worst case at level ``a`` of the static design ``design``
    with the scenario's own weights for it (its ``[controllers.DESIGN]`` entry)."""

    kind: str = "worst-case"
    design: str = "anisotropic"
    a: float = 0.25

    scalar_std_only: ClassVar[bool] = True

    def __post_init__(self) -> None:
        super().__post_init__()
        if self.design not in DESIGNS:
            raise BadInput(f"design: must be one of {', '.join(DESIGNS)}, got {self.design!r}")
        check_finite_at_least("a", self.a, 0.0)

    def shaping_filter(self, loop_of: LoopOf):
        from synthesis.shaping import worst_case_disturbance
        return worst_case_disturbance(loop_of(self.design), self.a)

    def unit_samples(self, steps: int, channels: int, rng: np.random.Generator,
                     loop_of: LoopOf, dt: float) -> np.ndarray:
        from synthesis.sampling import sample
        shaping = self.shaping_filter(loop_of)
        if shaping.channels != channels:
            raise BadInput(f"kind 'worst-case': the loop of {self.design!r} has "
                           f"{shaping.channels} disturbance inputs, this stream {channels}")
        return sample(shaping.filter, steps, rng)
