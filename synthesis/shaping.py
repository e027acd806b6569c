"""Shaping filters: white noise in, a disturbance of prescribed mean anisotropy out (THEORY).

Two kinds, both returned as a :class:`ShapingFilter` of unit power (``E|w_k|^2 = m``, so the
disturbance's std is a separate setting: a scalar std ``s`` gives ``s * w``, which has the
same mean anisotropy; a per-channel ``diag(s)`` changes it, recompute with
:func:`synthesis.sysnorm.mean_anisotropy`):

- :func:`anisotropic_filter`: a coloured disturbance of mean anisotropy exactly ``level``
  from a spectral *shape* (random and seeded, or given), by solving for one scalar parameter;
- :func:`worst_case_disturbance`: the worst-case input of a closed loop at level ``a``
  (THEORY, the Riccati method, :func:`synthesis.sysnorm.worst_case_filter`).

The family of :func:`anisotropic_filter`. A shape is a stable, minimum-phase, square
``H(z) = C (zI - A)^-1 B + I`` (its feedthrough normalised to ``I``: ``H`` is replaced by
``H D^-1``). The family is its frequency scaling ``G_t(z) = H(z / t)``: poles and zeros of
``G_t`` are ``t`` times those of ``H``, its impulse response is ``t^k h_k``. Let
``r = max(|poles|, |zeros|)`` of ``H`` and ``u = t r`` in ``[0, 1)``. Then, for every ``u``:

1. ``G_t`` is stable and minimum phase with ``G_t(inf) = I``, so its innovations covariance is
   ``Sigma_e = I`` and THEORY's formula gives ``A(u) = (m/2) ln(||G_t||_2^2 / m)``;
2. ``||G_t||_2^2 = sum_k t^{2k} ||h_k||_F^2`` (``h_0 = I``) is a power series in ``t^2`` with
   nonnegative coefficients: continuous, strictly increasing unless ``H = I``, equal to ``m``
   at ``t = 0``. So ``A(0) = 0`` (white), ``A`` is continuous and strictly increasing on
   ``[0, 1)``, and ``A = level`` has exactly one root, found by ``brentq`` on the bracket
   ``[0, U_MAX]``;
3. if a pole of ``H`` sets ``r``, ``||G_t||_2 -> inf`` as ``u -> 1`` (monotone convergence of
   the series to the H2 norm of a system with a pole on the circle) and every level is
   reachable in exact arithmetic. The filters stop at ``u = U_MAX`` (pole radius
   ``1 - 1e-9``: a correlation time of 1e9 samples, longer than any sequence that could show
   the level), so the reachable range is ``[0, A(U_MAX)]`` (about 10 for one channel of
   order 1). If a zero sets ``r``, ``A`` stays bounded (a zero on the circle is harmless to
   the H2 norm) and the range is ``[0, A(U_MAX)]`` as well. Levels beyond the range raise a
   ValueError naming it.

The random shape is an all-pole (vector autoregressive) model ``w_k = sum_i Phi_i w_{k-i} +
e_k`` with Gaussian ``Phi_i`` scaled so its companion matrix has spectral radius 1: all its
zeros lie at the origin, so a pole sets ``r`` and ``G_t`` is the VAR with coefficients
``t^i Phi_i``, poles of radius ``<= u``.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np
from scipy.optimize import brentq

from moving_slide.errors import BadInput
from synthesis.sysnorm import StateSpace, h2_norm, mean_anisotropy, worst_case_filter

__all__ = ["U_MAX", "ShapingFilter", "white_filter", "random_shape", "anisotropic_filter",
           "reachable_level", "worst_case_disturbance"]

# the largest scaling u = t r: pole radius of the shaping filter at most 1 - 1e-9
U_MAX = 1.0 - 1e-9
_KINDS = ("white", "anisotropic", "worst-case")


@dataclass(frozen=True)
class ShapingFilter:
    """A unit-power shaping filter: white noise ``e`` (``filter.m`` channels, identity
    covariance) through ``filter`` gives the disturbance ``w`` (``filter.p`` channels) with
    ``E|w_k|^2 = filter.p``.

    ``kind``: "white", "anisotropic" or "worst-case". ``level``: the requested mean anisotropy.
    ``mean_anisotropy``: the output's mean anisotropy by THEORY's innovations formula
    (:func:`synthesis.sysnorm.mean_anisotropy`), an independent check of ``level``.
    ``parameter``: the solved scalar ``u`` of the scaling family (``0`` for white, None for
    the worst case, whose Riccati ``q`` sysnorm does not expose).
    """

    filter: StateSpace
    kind: str
    level: float
    mean_anisotropy: float
    parameter: float | None

    def __post_init__(self) -> None:
        if self.kind not in _KINDS:
            raise BadInput(f"kind: must be one of {', '.join(_KINDS)}, got {self.kind!r}")
        if self.filter.m < self.filter.p:
            raise BadInput(f"filter: needs at least as many inputs as outputs "
                             f"({self.filter.m} < {self.filter.p})")
        self.filter.require_stable()

    @property
    def channels(self) -> int:
        """Number of disturbance channels m."""
        return self.filter.p


def _check_level(level: float) -> float:
    level = float(level)
    if not (math.isfinite(level) and level >= 0.0):
        raise BadInput(f"level: mean anisotropy must be finite and >= 0, got {level}")
    return level


def _check_channels(m: int) -> int:
    if isinstance(m, bool) or not isinstance(m, (int, np.integer)) or m < 1:
        raise BadInput(f"m: number of channels must be an integer >= 1, got {m!r}")
    return int(m)


def _unit_power(filt: StateSpace) -> StateSpace:
    """filt scaled so that E|w|^2 = p for unit white input: ||filt||_2^2 = p."""
    c = math.sqrt(filt.p) / h2_norm(filt)
    return StateSpace(filt.A, filt.B, c * filt.C, c * filt.D, filt.dt)


def white_filter(m: int, dt: float = 1.0) -> ShapingFilter:
    """The identity filter: unit white noise, mean anisotropy 0.

    Examples
    --------
    >>> white_filter(3).mean_anisotropy
    0.0
    """
    m = _check_channels(m)
    identity = StateSpace(np.zeros((0, 0)), np.zeros((0, m)), np.zeros((m, 0)), np.eye(m), dt)
    return ShapingFilter(identity, "white", 0.0, 0.0, 0.0)


def random_shape(m: int, rng: np.random.Generator, order: int = 2,
                 dt: float = 1.0) -> StateSpace:
    """A random all-pole shape ``(I - sum_i Phi_i z^-i)^-1``, companion spectral radius 1.

    ``Phi_i`` have independent standard normal entries, then ``Phi_i <- Phi_i / rho^i`` with
    ``rho`` the spectral radius of the companion matrix. State ``x_k = (w_{k-1}, ...,
    w_{k-order})``. The shape itself is not stable (radius 1); :func:`anisotropic_filter`
    scales it inside the disc.

    Examples
    --------
    >>> H = random_shape(2, np.random.default_rng(0))
    >>> H.n, H.m, H.p, round(H.spectral_radius, 12)
    (4, 2, 2, 1.0)
    """
    m = _check_channels(m)
    if isinstance(order, bool) or not isinstance(order, (int, np.integer)) or order < 1:
        raise BadInput(f"order: must be an integer >= 1, got {order!r}")
    n = m * order
    coefficients = rng.standard_normal((m, n))          # [Phi_1 ... Phi_order]
    companion = np.vstack([coefficients, np.eye(n - m, n)])
    rho = float(np.abs(np.linalg.eigvals(companion)).max())
    if not rho > 0.0:  # nilpotent: probability zero for Gaussian coefficients
        raise BadInput("rng: drew a nilpotent companion matrix, use another seed")
    powers = np.repeat(rho ** -np.arange(1.0, order + 1.0), m)
    coefficients = coefficients * powers                # Phi_i / rho^i
    companion = np.vstack([coefficients, np.eye(n - m, n)])
    B = np.eye(n, m)
    return StateSpace(companion, B, coefficients, np.eye(m), dt)


@dataclass(frozen=True)
class _Family:
    """G_u(z) = H(z r / u) of a normalised shape H (D = I): (u/r A, u/r B, C, I)."""

    shape: StateSpace
    radius: float  # r = max(|poles|, |zeros|) of the shape

    def member(self, u: float) -> StateSpace:
        t = u / self.radius
        H = self.shape
        return StateSpace(t * H.A, t * H.B, H.C, H.D, H.dt)

    def anisotropy(self, u: float) -> float:
        """A(u) = (m/2) ln(||G_u||_2^2 / m) (module docstring, point 1)."""
        m = self.shape.p
        return 0.5 * m * math.log(h2_norm(self.member(u)) ** 2 / m)


def _family(shape: StateSpace) -> _Family:
    """Validate a shape and normalise it to feedthrough I (module docstring)."""
    if shape.m != shape.p:
        raise BadInput(f"shape: must be square (as many inputs as outputs), got "
                         f"{shape.p} outputs and {shape.m} inputs")
    if shape.n == 0:
        raise BadInput("shape: is static (no states), its family is white only; "
                         "the reachable range is [0, 0]")
    cond = np.linalg.cond(shape.D)
    if not cond < 1e12:
        raise BadInput(f"shape: feedthrough D must be invertible (condition number "
                         f"{cond:.3g} must be < 1e12)")
    D_inv = np.linalg.inv(shape.D)
    B = shape.B @ D_inv
    poles = float(np.abs(np.linalg.eigvals(shape.A)).max())
    zeros = float(np.abs(np.linalg.eigvals(shape.A - B @ shape.C)).max())
    if zeros >= 1.0:
        raise BadInput(f"shape: must be minimum phase (largest zero radius {zeros:.6g} "
                         f"must be < 1); use the minimum-phase spectral factor")
    if poles > 1.0 + 1e-9:  # a radius of 1 up to rounding (random_shape) is fine
        raise BadInput(f"shape: poles must lie in the closed unit disc (largest radius "
                         f"{poles:.12g} must be <= 1)")
    radius = max(poles, zeros)
    if not radius > 0.0:
        raise BadInput("shape: all poles and zeros lie at the origin (a FIR shape with "
                         "nilpotent zeros); the scaling family is unbounded, pass another")
    return _Family(StateSpace(shape.A, B, shape.C, np.eye(shape.m), shape.dt), radius)


def reachable_level(shape: StateSpace) -> float:
    """The largest mean anisotropy :func:`anisotropic_filter` reaches with ``shape``: A(U_MAX).

    Examples
    --------
    >>> round(reachable_level(random_shape(1, np.random.default_rng(0), order=1)), 3)
    10.015
    """
    return _family(shape).anisotropy(U_MAX)


def anisotropic_filter(level: float, m: int | None = None, *,
                       rng: np.random.Generator | None = None,
                       shape: StateSpace | None = None, order: int = 2,
                       dt: float = 1.0) -> ShapingFilter:
    """A unit-power filter whose output has mean anisotropy exactly ``level``.

    Parameters
    ----------
    level : float
        Mean anisotropy ``A >= 0`` of the output; ``0`` returns :func:`white_filter`.
    m : int, optional
        Channels; needed for a random shape, taken from ``shape`` otherwise.
    rng : numpy.random.Generator, optional
        Draws the random shape (:func:`random_shape` of ``order``) when ``shape`` is None.
    shape : StateSpace, optional
        A given spectral shape: square, stable, minimum phase, invertible feedthrough.
    order : int
        Order of the random all-pole shape.
    dt : float
        Sampling period of the returned filter (a given shape keeps its own).

    Returns
    -------
    ShapingFilter
        ``parameter`` is the solved ``u`` in ``[0, U_MAX]`` (the filter's largest pole and
        zero radius); ``mean_anisotropy`` its independently computed level (innovations
        Riccati), equal to ``level`` to about 1e-12.

    Raises
    ------
    ValueError
        For a bad level or shape, or a level outside the family's reachable range
        ``[0, reachable_level(shape)]`` (the message names it).

    Examples
    --------
    >>> f = anisotropic_filter(0.5, 6, rng=np.random.default_rng(1))
    >>> round(f.mean_anisotropy, 9), f.channels
    (0.5, 6)
    """
    level = _check_level(level)
    if shape is None:
        if m is None or rng is None:
            raise BadInput("m, rng: a random shape needs both the number of channels and a "
                             "numpy Generator (or pass shape)")
        shape = random_shape(m, rng, order, dt)
    elif m is not None and m != shape.p:
        raise BadInput(f"m: {m} disagrees with the shape's {shape.p} channels")
    if level == 0.0:
        return white_filter(shape.p, shape.dt)
    family = _family(shape)
    top = family.anisotropy(U_MAX)
    if not level <= top:
        raise BadInput(f"level: {level} is outside the range [0, {top:.6g}] this shape's "
                         f"family reaches (pole radius <= {U_MAX}); use a smaller level or "
                         f"another shape")
    # A(u) increasing from 0 (module docstring): one root; solved in s = -ln(1 - u), which
    # spreads out the end of the interval where A grows like -(m/2) ln(1 - u)
    s_max = -math.log1p(-U_MAX)

    def excess(s: float) -> float:
        return family.anisotropy(-math.expm1(-s)) - level

    s = brentq(excess, 0.0, s_max, xtol=1e-14, rtol=8.9e-16, maxiter=200)
    u = -math.expm1(-s)
    filt = _unit_power(family.member(u))
    return ShapingFilter(filt, "anisotropic", level, mean_anisotropy(filt), u)


def worst_case_disturbance(loop: StateSpace, a: float) -> ShapingFilter:
    """The worst-case input of a stable closed loop at mean anisotropy level ``a``.

    THEORY's Riccati method (:func:`synthesis.sysnorm.worst_case_filter`), scaled to unit
    power. White noise through it has mean anisotropy ``a``, and its power gain through
    ``loop``, ``||loop G||_2 / ||G||_2``, is the loop's anisotropic norm ``||loop||_a``.

    Examples
    --------
    >>> from synthesis.plant import paper_plant
    >>> from synthesis.statefbk import closed_loop, h2_design
    >>> plant = paper_plant()
    >>> loop = closed_loop(plant, h2_design(plant).Kx)
    >>> round(worst_case_disturbance(loop, 0.25).mean_anisotropy, 9)
    0.25
    """
    a = _check_level(a)
    if a == 0.0:
        return white_filter(loop.m, loop.dt)
    filt = _unit_power(worst_case_filter(loop, a))
    return ShapingFilter(filt, "worst-case", a, mean_anisotropy(filt), None)
