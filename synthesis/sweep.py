"""gamma(a): anisotropic designs over a grid of mean anisotropy levels, from the H2 design
(a = 0, gamma = ||T_zw||_2 / sqrt(m_w)) towards the H-infinity design (a -> infinity)."""

from __future__ import annotations

from collections.abc import Sequence
from dataclasses import dataclass

import numpy as np

from moving_slide.errors import BadInput
from synthesis.plant import GeneralisedPlant
from synthesis.statefbk import SynthesisResult, anisotropic_design, h2_design, hinf_design

__all__ = ["DEFAULT_LEVELS", "Sweep", "sweep"]

DEFAULT_LEVELS = (0.0, 1e-3, 0.01, 0.1, 0.25, 0.5, 1.0, 2.0, 5.0, 10.0, 20.0)


def _distance(K: np.ndarray, reference: np.ndarray) -> float:
    return float(np.linalg.norm(K - reference) / np.linalg.norm(reference))


@dataclass(frozen=True)
class Sweep:
    """Anisotropic designs at each level and the two limiting designs."""

    designs: tuple[SynthesisResult, ...]
    h2: SynthesisResult
    hinf: SynthesisResult

    def rows(self) -> list[dict[str, object]]:
        """One JSON-ready row per level: the design plus its gain's relative distance to the
        H2 and H-infinity gains."""
        return [{**result.as_dict(),
                 "kx_distance_h2": _distance(result.Kx, self.h2.Kx),
                 "kx_distance_hinf": _distance(result.Kx, self.hinf.Kx)}
                for result in self.designs]

    def table(self) -> str:
        """A readable table of gamma(a) between its limits."""
        lines = [f"H2 design:   ||T||_2 = {self.h2.gamma:.6g}    "
                 f"H-inf design: ||T||_inf = {self.hinf.gamma:.6g}",
                 f"{'a':>8} {'gamma':>12} {'gamma/hinf':>11} {'|K-K2|/|K2|':>12} "
                 f"{'|K-Kinf|/|Kinf|':>16} {'h2':>10} {'hinf':>10} {'iter':>5} {'wall_s':>7}"]
        for row, result in zip(self.rows(), self.designs):
            lines.append(f"{result.a:8.4g} {result.gamma:12.6g} "
                         f"{result.gamma / self.hinf.gamma:11.6f} "
                         f"{row['kx_distance_h2']:12.4g} {row['kx_distance_hinf']:16.4g} "
                         f"{result.norms['h2']:10.5g} {result.norms['hinf']:10.5g} "
                         f"{result.iterations:5d} {result.wall_s:7.3f}")
        return "\n".join(lines)


def sweep(plant: GeneralisedPlant, levels: Sequence[float] = DEFAULT_LEVELS) -> Sweep:
    """Anisotropic designs at each level (sorted), with the H2 and H-infinity designs."""
    ordered = sorted(float(a) for a in levels)
    if not ordered:
        raise BadInput("levels: need at least one mean anisotropy level")
    return Sweep(designs=tuple(anisotropic_design(plant, a) for a in ordered),
                 h2=h2_design(plant, ordered[0]), hinf=hinf_design(plant, ordered[-1]))
