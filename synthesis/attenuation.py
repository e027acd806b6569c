"""Attenuation on the linear plant: the power gain of closed loops under a chosen disturbance.

The three static designs (H2, H-infinity, anisotropic at level ``a``; :mod:`synthesis.statefbk`)
close the regulation plant, ``T_zw = closed_loop(plant, Kx)`` (eq. 7), and one disturbance
sequence ``w`` (a :class:`synthesis.shaping.ShapingFilter` driven by seeded white noise) drives
all of them. The *power gain* is ``RMS(z) / RMS(w)``, with ``RMS(v)^2`` the mean of ``|v_k|^2``
over the samples. It estimates ``||T G||_2 / ||G||_2`` (also reported, exactly), and the issue's
identities follow from THEORY:

- white ``w``: the power gain is ``||T||_2 / sqrt(m_w)``, the anisotropic norm at level 0;
- the worst case of loop D at level ``a``: D's power gain is ``||T_D||_a``;
- any ``w`` of mean anisotropy ``a``: no loop's power gain exceeds its ``||T||_a``.

The filter and the loops form one system (state ``[x_G; x_1; ...]``, output ``[w; z_1; ...]``)
started in its stationary distribution: no start-up transient.

Confidence intervals are by *batch means*: the sequence is cut into B contiguous batches
(default 20) and the ratio of sums ``R = sum |z|^2 / sum |w|^2`` gets the delta-method
standard error of a ratio estimator from the batch sums, with Student's t at B - 1 degrees of
freedom; the interval for the gain is the square root of that for R. Valid when a batch is
much longer than the loop's and the filter's correlation time (1e4 samples against tens here).
"""

from __future__ import annotations

import math
from collections.abc import Mapping, Sequence
from dataclasses import dataclass

import numpy as np
import scipy.linalg as sla
from scipy.stats import t as student_t

from moving_slide.errors import BadInput
from synthesis.anisotropy_estimate import estimate_mean_anisotropy
from synthesis.plant import GeneralisedPlant
from synthesis.registry import METHODS
from synthesis.sampling import simulate, stationary_state
from synthesis.shaping import ShapingFilter, anisotropic_filter, white_filter, worst_case_disturbance
from synthesis.statefbk import anisotropic_design, closed_loop, h2_design, hinf_design
from synthesis.sysnorm import StateSpace, anisotropic_norm, h2_norm, hinf_norm

__all__ = ["DESIGNS", "PowerGain", "power_gain", "DisturbanceSpec", "DisturbanceSummary",
           "AttenuationResult", "Comparison", "design_gains", "compare_loops",
           "compare_designs", "AttenuationSweep", "sweep_worst_case"]

DESIGNS = tuple(METHODS)  # the registered synthesis methods (synthesis.registry)
_KINDS = ("white", "anisotropic", "worst-case")


@dataclass(frozen=True)
class PowerGain:
    """RMS(z) / RMS(w) and its 95 % confidence interval by batch means (module docstring)."""

    value: float
    ci95: tuple[float, float]
    batches: int


def power_gain(w: np.ndarray, z: np.ndarray, batches: int = 20) -> PowerGain:
    """The power gain ``RMS(z) / RMS(w)`` of paired sequences, with a batch-means 95 % CI.

    Parameters
    ----------
    w, z : ndarray, shape (N, m_w) and (N, m_z)
        Disturbance and output, sample k of each in row k (1-D arrays are one channel).
    batches : int
        Number B >= 2 of contiguous batches for the interval (each at least 2 samples; a
        trailing remainder of fewer than B samples is dropped from the interval only).

    Returns
    -------
    PowerGain

    Examples
    --------
    >>> rng = np.random.default_rng(0)
    >>> w = rng.standard_normal((100_000, 2))
    >>> g = power_gain(w, 0.5 * w)
    >>> round(g.value, 12), g.ci95[0] <= 0.5 <= g.ci95[1]
    (0.5, True)
    """
    w = np.asarray(w, dtype=float)
    z = np.asarray(z, dtype=float)
    w = w[:, None] if w.ndim == 1 else w
    z = z[:, None] if z.ndim == 1 else z
    if w.ndim != 2 or z.ndim != 2 or w.shape[0] != z.shape[0]:
        raise BadInput(f"w, z: must be (N, m) arrays with the same N, got shapes "
                         f"{np.shape(w)} and {np.shape(z)}")
    if isinstance(batches, bool) or not isinstance(batches, (int, np.integer)) or batches < 2:
        raise BadInput(f"batches: must be an integer >= 2, got {batches!r}")
    N = w.shape[0]
    if N < 2 * batches:
        raise BadInput(f"w, z: {N} samples are too few for {batches} batches of >= 2")
    w_power = np.sum(w ** 2, axis=1)
    z_power = np.sum(z ** 2, axis=1)
    total_w = float(np.sum(w_power))
    if not total_w > 0.0:
        raise BadInput("w: the disturbance is identically zero; the power gain is undefined")
    ratio = float(np.sum(z_power)) / total_w
    length = N // batches
    c = w_power[:length * batches].reshape(batches, length).sum(axis=1)
    a = z_power[:length * batches].reshape(batches, length).sum(axis=1)
    r_batched = float(a.sum() / c.sum())
    residual = a - r_batched * c
    se = math.sqrt(float(np.sum(residual ** 2)) / (batches - 1) / batches) / float(c.mean())
    half = float(student_t.ppf(0.975, batches - 1)) * se
    ci = (math.sqrt(max(ratio - half, 0.0)), math.sqrt(ratio + half))
    return PowerGain(math.sqrt(ratio), ci, int(batches))


@dataclass(frozen=True)
class DisturbanceSpec:
    """Which disturbance: ``white``, ``anisotropic`` (``level``, a random seeded shape of
    ``order``) or ``worst-case`` (of the loop ``design`` at ``level``).

    Examples
    --------
    >>> DisturbanceSpec.parse("worst-case:anisotropic", a=0.25)
    DisturbanceSpec(kind='worst-case', level=0.25, design='anisotropic', order=2)
    >>> str(DisturbanceSpec.parse("anisotropic:0.5", a=0.25))
    'anisotropic:0.5'
    """

    kind: str
    level: float = 0.0
    design: str | None = None
    order: int = 2

    def __post_init__(self) -> None:
        if self.kind not in _KINDS:
            raise BadInput(f"kind: must be one of {', '.join(_KINDS)}, got {self.kind!r}")
        level = float(self.level)
        if not (math.isfinite(level) and level >= 0.0):
            raise BadInput(f"level: mean anisotropy must be finite and >= 0, got {self.level}")
        if self.kind == "white" and level != 0.0:
            raise BadInput(f"level: white noise has mean anisotropy 0, got {self.level}")
        object.__setattr__(self, "level", level)
        if (self.kind == "worst-case") != (self.design is not None):
            raise BadInput(f"design: a worst-case disturbance needs a design and the others "
                             f"none, got kind {self.kind!r} with design {self.design!r}")
        if self.design is not None and self.design not in DESIGNS:
            raise BadInput(f"design: must be one of {', '.join(DESIGNS)}, got {self.design!r}")
        if isinstance(self.order, bool) or not isinstance(self.order, int) or self.order < 1:
            raise BadInput(f"order: must be an integer >= 1, got {self.order!r}")

    @classmethod
    def parse(cls, text: str, a: float) -> DisturbanceSpec:
        """``white``, ``anisotropic:LEVEL`` or ``worst-case:DESIGN`` (at level ``a``)."""
        kind, _, argument = str(text).strip().partition(":")
        if kind == "white" and not argument:
            return cls("white")
        if kind == "anisotropic" and argument:
            try:
                level = float(argument)
            except ValueError:
                raise BadInput(f"disturbance: LEVEL of {text!r} must be a number") from None
            return cls("anisotropic", level)
        if kind == "worst-case" and argument:
            return cls("worst-case", a, argument)
        raise BadInput(f"disturbance: must be white, anisotropic:LEVEL or worst-case:DESIGN "
                         f"(DESIGN one of {', '.join(DESIGNS)}), got {text!r}")

    def __str__(self) -> str:
        if self.kind == "white":
            return "white"
        if self.kind == "anisotropic":
            return f"anisotropic:{self.level:g}"
        return f"worst-case:{self.design}"

    def shaping_filter(self, loops: Mapping[str, StateSpace], m_w: int,
                       rng: np.random.Generator, dt: float = 1.0) -> ShapingFilter:
        """The unit-power shaping filter this spec names (``rng`` draws a random shape)."""
        if self.kind == "white":
            return white_filter(m_w, dt)
        if self.kind == "anisotropic":
            return anisotropic_filter(self.level, m_w, rng=rng, order=self.order, dt=dt)
        if self.design not in loops:
            raise BadInput(f"design: {self.design!r} is not among the loops "
                             f"{', '.join(loops)}")
        return worst_case_disturbance(loops[self.design], self.level)


@dataclass(frozen=True)
class DisturbanceSummary:
    """The disturbance that was applied: its kind, exact and estimated mean anisotropy."""

    kind: str
    spec: str
    mean_anisotropy: float
    estimated_mean_anisotropy: float
    n_samples: int
    seed: int

    def as_dict(self) -> dict[str, object]:
        return {"kind": self.kind, "spec": self.spec, "mean_anisotropy": self.mean_anisotropy,
                "estimated_mean_anisotropy": self.estimated_mean_anisotropy,
                "n_samples": self.n_samples, "seed": self.seed}


@dataclass(frozen=True)
class AttenuationResult:
    """One loop under one disturbance: measured power gain and the loop's norms.

    ``expected_power_gain`` is the exact ``||T G||_2 / ||G||_2`` the measurement estimates;
    ``anisotropic_norm`` is ``||T||_level`` at the disturbance's requested level ``level``
    (its mean anisotropy by construction; the summary reports the independently computed one).
    """

    power_gain: float
    power_gain_ci95: tuple[float, float]
    expected_power_gain: float
    h2_norm: float
    hinf_norm: float
    anisotropic_norm: float
    level: float

    def as_dict(self) -> dict[str, object]:
        return {"power_gain": self.power_gain, "power_gain_ci95": list(self.power_gain_ci95),
                "expected_power_gain": self.expected_power_gain, "h2_norm": self.h2_norm,
                "hinf_norm": self.hinf_norm, "anisotropic_norm": self.anisotropic_norm,
                "level": self.level}


@dataclass(frozen=True)
class Comparison:
    """Every loop under one disturbance sequence (the CLI's JSON: :meth:`as_dict`)."""

    disturbance: DisturbanceSummary
    designs: dict[str, AttenuationResult]

    def as_dict(self) -> dict[str, object]:
        return {"disturbance": self.disturbance.as_dict(),
                "designs": {name: result.as_dict() for name, result in self.designs.items()}}

    def best(self) -> str:
        """The loop with the smallest measured power gain."""
        return min(self.designs, key=lambda name: self.designs[name].power_gain)


def _fan_out(filt: StateSpace, loops: Sequence[StateSpace]) -> StateSpace:
    """One system: filt's output w drives every loop; output [w; z_1; ...; z_k]."""
    A = sla.block_diag(filt.A, *(loop.A for loop in loops))
    B = np.vstack([filt.B] + [loop.B @ filt.D for loop in loops])
    C = sla.block_diag(filt.C, *(loop.C for loop in loops))
    D = np.vstack([filt.D] + [loop.D @ filt.D for loop in loops])
    row = filt.n
    for loop in loops:  # loop state driven by the filter state: B_i C_G, output D_i C_G
        A[row:row + loop.n, :filt.n] = loop.B @ filt.C
        row += loop.n
    out = filt.p
    for loop in loops:
        C[out:out + loop.p, :filt.n] = loop.D @ filt.C
        out += loop.p
    return StateSpace(A, B, C, D, filt.dt)


def _drive(filt: StateSpace, loops: Sequence[StateSpace], n_samples: int,
           rng: np.random.Generator) -> tuple[np.ndarray, list[np.ndarray]]:
    """w = filt(e) and z_i = loop_i(w), e unit white, all started in the joint stationary
    state of :func:`_fan_out` (``rng`` draws it first, then e); simulated block by block
    (the fan-out's A is block lower triangular), which costs sum n_i^2 instead of (sum n_i)^2."""
    if isinstance(n_samples, bool) or not isinstance(n_samples, (int, np.integer)) \
            or n_samples < 1:
        raise BadInput(f"n_samples: must be an integer >= 1, got {n_samples!r}")
    x0 = stationary_state(_fan_out(filt, loops), rng)
    w = simulate(filt, rng.standard_normal((int(n_samples), filt.m)), x0[:filt.n])
    outputs, row = [], filt.n
    for loop in loops:
        outputs.append(simulate(loop, w, x0[row:row + loop.n]))
        row += loop.n
    return w, outputs


def _loop_norms(loop: StateSpace, level: float,
                hinf: float | None = None) -> tuple[float, float, float]:
    """(||T||_2, ||T||_inf, ||T||_level); ``hinf`` may pass a known ||T||_inf. ValueError if
    ||T||_level is not resolved in double precision."""
    hinf = hinf_norm(loop)[0] if hinf is None else hinf
    aniso = anisotropic_norm(loop, level, hinf)
    if not aniso.resolved:
        low, high = aniso.interval
        raise BadInput(f"level: {level} is too large to resolve the anisotropic norm in "
                         f"double precision (it lies in [{low:.10g}, {high:.10g}])")
    return h2_norm(loop), hinf, aniso.value


def compare_loops(loops: Mapping[str, StateSpace], disturbance: DisturbanceSpec | ShapingFilter,
                  n_samples: int = 200_000, seed: int = 0,
                  batches: int = 20) -> Comparison:
    """Drive every loop with the same seeded disturbance and measure its power gain.

    Parameters
    ----------
    loops : mapping name -> StateSpace
        Stable closed loops ``T_zw`` with the same number of disturbance inputs m_w.
    disturbance : DisturbanceSpec or ShapingFilter
        A spec (a worst case names one of ``loops``), or a ready filter, e.g. of a given
        spectral shape (:func:`synthesis.shaping.anisotropic_filter`).
    n_samples : int
        Length N of the sequence.
    seed : int
        ``numpy.random.SeedSequence(seed).spawn(2)``: the first child draws a random shape,
        the second the initial state and the white noise.
    batches : int
        Batches of the confidence interval (:func:`power_gain`).

    Returns
    -------
    Comparison

    Examples
    --------
    >>> one = np.ones((1, 1))
    >>> loop = StateSpace(0.5 * one, one, one, 0 * one)   # ||T||_2 = 1 / sqrt(0.75)
    >>> c = compare_loops({"lag": loop}, DisturbanceSpec("white"), 100_000, seed=1)
    >>> r = c.designs["lag"]
    >>> round(r.expected_power_gain, 6), abs(r.power_gain / r.expected_power_gain - 1) < 0.02
    (1.154701, True)
    """
    if not loops:
        raise BadInput("loops: need at least one closed loop")
    widths = {name: loop.m for name, loop in loops.items()}
    if len(set(widths.values())) != 1:
        raise BadInput(f"loops: must all have the same number of disturbance inputs, got "
                         f"{widths}")
    if isinstance(seed, bool) or not isinstance(seed, (int, np.integer)) or seed < 0:
        raise BadInput(f"seed: must be an integer >= 0, got {seed!r}")
    m_w = next(iter(widths.values()))
    dt = next(iter(loops.values())).dt
    shape_seed, noise_seed = np.random.SeedSequence(int(seed)).spawn(2)
    if isinstance(disturbance, ShapingFilter):
        shaping, kind = disturbance, disturbance.kind
        label = f"anisotropic:{shaping.level:g}" if kind == "anisotropic" else kind
    else:
        shaping = disturbance.shaping_filter(loops, m_w, np.random.default_rng(shape_seed), dt)
        kind, label = disturbance.kind, str(disturbance)
    if shaping.channels != m_w:
        raise BadInput(f"disturbance: has {shaping.channels} channels, the loops take {m_w}")
    G = shaping.filter
    names = list(loops)
    w, outputs = _drive(G, [loops[name] for name in names], n_samples,
                        np.random.default_rng(noise_seed))
    level = shaping.level
    filter_power = h2_norm(G)
    results = {}
    for name, z in zip(names, outputs):
        loop = loops[name]
        gain = power_gain(w, z, batches)
        h2, hinf, aniso = _loop_norms(loop, level)
        results[name] = AttenuationResult(
            power_gain=gain.value, power_gain_ci95=gain.ci95,
            expected_power_gain=h2_norm(loop.series(G)) / filter_power,
            h2_norm=h2, hinf_norm=hinf, anisotropic_norm=aniso, level=level)
    summary = DisturbanceSummary(kind=kind, spec=label, mean_anisotropy=shaping.mean_anisotropy,
                                 estimated_mean_anisotropy=estimate_mean_anisotropy(w).value,
                                 n_samples=int(n_samples), seed=int(seed))
    return Comparison(summary, results)


def design_gains(plant: GeneralisedPlant, a: float) -> dict[str, np.ndarray]:
    """Kx of the H2, H-infinity and anisotropic (at level ``a``) designs (statefbk)."""
    return {"h2": h2_design(plant, a).Kx, "hinf": hinf_design(plant, a).Kx,
            "anisotropic": anisotropic_design(plant, a).Kx}


def _loops(plant: GeneralisedPlant, gains: Mapping[str, np.ndarray]) -> dict[str, StateSpace]:
    missing = [name for name in DESIGNS if name not in gains]
    if missing:
        raise BadInput(f"gains: missing the designs {', '.join(missing)} (need "
                         f"{', '.join(DESIGNS)})")
    return {name: closed_loop(plant, np.asarray(gains[name], dtype=float)) for name in DESIGNS}


def compare_designs(plant: GeneralisedPlant, disturbance: DisturbanceSpec | str,
                    a: float = 0.25, n_samples: int = 200_000, seed: int = 0,
                    gains: Mapping[str, np.ndarray] | None = None,
                    batches: int = 20) -> Comparison:
    """The three designs' closed loops under one disturbance (the ``attenuation`` command).

    Parameters
    ----------
    plant : GeneralisedPlant
        The regulation plant (eqs. 1-3, 13).
    disturbance : DisturbanceSpec or str
        ``white``, ``anisotropic:LEVEL`` or ``worst-case:DESIGN`` (a worst case at level a).
    a : float
        Level of the anisotropic design (and of a worst case given as text).
    n_samples, seed, batches
        As :func:`compare_loops`.
    gains : mapping design -> Kx, optional
        Precomputed gains (e.g. from a cache) for ``h2``, ``hinf``, ``anisotropic``; designed
        by :func:`design_gains` otherwise.

    Returns
    -------
    Comparison

    Examples
    --------
    >>> from synthesis.plant import paper_plant
    >>> c = compare_designs(paper_plant(), "worst-case:anisotropic", 0.25, 50_000)
    >>> c.best(), round(c.designs["anisotropic"].anisotropic_norm, 4)
    ('anisotropic', 0.1054)
    """
    spec = (disturbance if isinstance(disturbance, DisturbanceSpec)
            else DisturbanceSpec.parse(disturbance, a))
    loops = _loops(plant, design_gains(plant, a) if gains is None else gains)
    return compare_loops(loops, spec, n_samples, seed, batches)


@dataclass(frozen=True)
class AttenuationSweep:
    """Power gains against the worst-case level: ``points[(level, design)]`` is the
    comparison of all loops under ``design``'s worst case at ``level``; ``curves[name]`` is
    ``||T_name||_a`` on ``curve_levels`` (the norm curves through the points)."""

    levels: tuple[float, ...]
    points: dict[tuple[float, str], Comparison]
    curve_levels: tuple[float, ...]
    curves: dict[str, tuple[float, ...]]

    def rows(self) -> list[dict[str, object]]:
        """One JSON-ready row per (level, worst case of design, loop)."""
        return [{"a": level, "worst_case_of": source, "design": name, **result.as_dict()}
                for (level, source), comparison in self.points.items()
                for name, result in comparison.designs.items()]


def sweep_worst_case(plant: GeneralisedPlant, levels: Sequence[float], a: float = 0.25,
                     n_samples: int = 200_000, seed: int = 0,
                     gains: Mapping[str, np.ndarray] | None = None, batches: int = 20,
                     curve_points: int = 41) -> AttenuationSweep:
    """Power gain of the three loops under each design's worst case, over levels (``--sweep-a``).

    The gains are fixed (the anisotropic one designed at ``a``); only the disturbance's level
    moves. Every point uses the same ``seed``. The norm curves are evaluated on
    ``curve_points`` levels from 0 to ``max(levels)``, plus the levels themselves.

    Examples
    --------
    >>> from synthesis.plant import paper_plant
    >>> s = sweep_worst_case(paper_plant(), [0.25], n_samples=20_000)
    >>> sorted(s.points), len(s.curves["h2"]) == len(s.curve_levels)
    ([(0.25, 'anisotropic'), (0.25, 'h2'), (0.25, 'hinf')], True)
    """
    ordered = tuple(sorted({float(level) for level in levels}))
    if not ordered:
        raise BadInput("levels: need at least one mean anisotropy level")
    if isinstance(curve_points, bool) or not isinstance(curve_points, int) or curve_points < 2:
        raise BadInput(f"curve_points: must be an integer >= 2, got {curve_points!r}")
    loops = _loops(plant, design_gains(plant, a) if gains is None else gains)
    points = {(level, source): compare_loops(loops, DisturbanceSpec("worst-case", level, source),
                                             n_samples, seed, batches)
              for level in ordered for source in DESIGNS}
    curve_levels = tuple(sorted(set(np.linspace(0.0, ordered[-1], curve_points).tolist())
                                | set(ordered)))
    hinf = {name: hinf_norm(loop)[0] for name, loop in loops.items()}
    curves = {name: tuple(_loop_norms(loop, level, hinf[name])[2] for level in curve_levels)
              for name, loop in loops.items()}
    return AttenuationSweep(ordered, points, curve_levels, curves)
