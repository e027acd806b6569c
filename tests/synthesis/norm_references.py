"""Independent references for the system norms, by other algorithms than synthesis.sysnorm:
random stable systems (three families), a dense frequency sweep refined locally (H-infinity),
the impulse-response sum (H2), and frequency-domain quadrature of the worst-case spectrum
(anisotropic norm). Nothing here calls the functions it is a reference for."""

from __future__ import annotations

import math

import numpy as np
import scipy.linalg as sla
from scipy.optimize import brentq, minimize_scalar

from synthesis.sysnorm import StateSpace, frequency_response

FAMILIES = ("random", "edge", "damped")


def random_system(family: str, n: int, m: int, p: int, radius: float, feedthrough: bool,
                  seed: int) -> StateSpace:
    """A stable system of one family (``seed`` fixes every entry):

    - ``random``: Gaussian A scaled to spectral radius ``radius`` (0.3-0.99);
    - ``edge``: real poles, the largest at +-``radius`` pushed to 0.95-0.999, so that peaks
      sit at or next to theta = 0 or pi (the ends of the crossing intervals);
    - ``damped``: lightly damped pole pairs 1e-5 to 3e-2 inside the circle, a third of them
      within 0.05 rad of theta = 0 and a third of pi;
    the last two in a random basis of condition number <= e^2.
    """
    rng = np.random.default_rng(seed)
    if family == "random":
        A = rng.standard_normal((n, n))
        A *= radius / np.abs(np.linalg.eigvals(A)).max()
    elif family == "edge":
        top = 0.95 + (radius - 0.3) / 0.69 * 0.049
        poles = rng.uniform(-top, top, n)
        poles[0] = top if rng.random() < 0.5 else -top
        T = _basis(rng, n)
        A = np.linalg.solve(T, np.diag(poles) @ T)
    elif family == "damped":
        blocks, size = [], 0
        while size < n:
            r = 1.0 - 10.0 ** rng.uniform(-5.0, -1.5)
            theta = [rng.uniform(0.0, math.pi), rng.uniform(0.0, 0.05),
                     math.pi - rng.uniform(0.0, 0.05)][int(rng.integers(3))]
            if n - size >= 2 and rng.random() < 0.7:
                c, s = r * math.cos(theta), r * math.sin(theta)
                blocks.append(np.array([[c, -s], [s, c]]))
                size += 2
            else:
                blocks.append(np.array([[r if rng.random() < 0.5 else -r]]))
                size += 1
        T = _basis(rng, n)
        A = np.linalg.solve(T, sla.block_diag(*blocks) @ T)
    else:
        raise ValueError(f"family: must be one of {FAMILIES}, got {family!r}")
    D = rng.standard_normal((p, m)) if feedthrough else np.zeros((p, m))
    return StateSpace(A, rng.standard_normal((n, m)), rng.standard_normal((p, n)), D)


def _basis(rng: np.random.Generator, n: int) -> np.ndarray:
    """A random orthogonal basis with column scales in [1/e, e]: condition number <= e^2.
    (An unconditioned random basis makes transients of 1e5 and more, where the Riccati
    solvers of the anisotropic norm and of hinf_norm_riccati give up: not this test's
    subject.)"""
    Q = np.linalg.qr(rng.standard_normal((n, n)))[0]
    return Q * np.exp(rng.uniform(-1.0, 1.0, n))


def sigma_max(sys: StateSpace, theta: np.ndarray | float) -> np.ndarray:
    return np.linalg.svd(frequency_response(sys, theta), compute_uv=False)[:, 0]


def hinf_by_sweep(sys: StateSpace, points: int = 2049) -> tuple[float, float]:
    """(max sigma_max, theta): a uniform grid on [0, pi] plus the pole angles, every grid-local
    maximum refined by bounded Brent search between its neighbours."""
    grid = np.unique(np.concatenate([np.linspace(0.0, math.pi, points),
                                     np.abs(np.angle(np.linalg.eigvals(sys.A)))]))
    values = sigma_max(sys, grid)
    best, where = float(values.max()), float(grid[int(np.argmax(values))])
    interior = (values[1:-1] >= values[:-2]) & (values[1:-1] >= values[2:])
    peaks = list(np.flatnonzero(interior) + 1)
    peaks += [0] if values[0] >= values[1] else []
    peaks += [grid.size - 1] if values[-1] >= values[-2] else []
    for i in peaks:
        lo, hi = grid[max(i - 1, 0)], grid[min(i + 1, grid.size - 1)]
        found = minimize_scalar(lambda t: -sigma_max(sys, t)[0], bounds=(lo, hi),
                                method="bounded", options={"xatol": 1e-14 * max(1.0, hi)})
        if -found.fun > best:
            best, where = float(-found.fun), float(found.x)
    return best, where


def h2_by_impulse_response(sys: StateSpace, tail: float = 1e-10) -> float:
    """sqrt(||D||^2 + sum_k ||C A^k B||^2), the Markov parameters C A^k B stacked by doubling
    ([B, AB, .., A^{K-1}B] -> [.., A^K (same)]) until ||A^K|| < tail."""
    blocks, power = sys.B, sys.A
    while np.linalg.norm(power, 2) >= tail:
        blocks = np.hstack([blocks, power @ blocks])
        power = power @ power
        if blocks.shape[1] > 2 ** 22:
            raise ValueError("impulse response: decays too slowly for the reference")
    return math.sqrt(float(np.sum((sys.C @ blocks) ** 2) + np.sum(sys.D ** 2)))


class WorstCaseSpectrum:
    """The anisotropic norm by quadrature over the unit circle (docs/theory.md: G G* =
    (I - q F*F)^{-1}). With lambda_i(theta) the m eigenvalues of F*F and means over theta:

        P(q)   = mean sum_i 1 / (1 - q lambda_i)                 (power of the input)
        N(q)^2 = mean sum_i lambda_i / (1 - q lambda_i) / P(q)    (its power gain)
        A(q)   = 1/2 [ m ln(P(q) / m) + mean sum_i ln(1 - q lambda_i) ]   (mean anisotropy)

    the last from A = -1/(4 pi) int ln det(m S / ((1/2pi) int tr S)) with S = (I - q F*F)^-1.
    The means are the periodic trapezoid rule on 2^k points (the half circle [0, pi] by
    symmetry, F real), doubled until q* (A(q*) = a) and N(q*) repeat to 1e-11."""

    def __init__(self, sys: StateSpace) -> None:
        self.sys, self.m = sys, sys.m
        self.lam = self._eigenvalues(np.linspace(0.0, math.pi, 2 ** 8 + 1))

    def _eigenvalues(self, theta: np.ndarray) -> np.ndarray:
        s = np.linalg.svd(frequency_response(self.sys, theta), compute_uv=False)
        lam = np.zeros((theta.size, self.m))
        lam[:, :s.shape[1]] = s ** 2
        return lam

    def _refine(self) -> None:
        """Halve the spacing: the new points between the present ones."""
        count = self.lam.shape[0] - 1
        theta = math.pi * (np.arange(count) + 0.5) / count
        finer = np.empty((2 * count + 1, self.m))
        finer[0::2], finer[1::2] = self.lam, self._eigenvalues(theta)
        self.lam = finer

    def _mean(self, values: np.ndarray) -> float:
        """Mean over the circle of a function of theta given on [0, pi] (trapezoid)."""
        return float((values[1:-1].sum() + 0.5 * (values[0] + values[-1]))
                     / (values.shape[0] - 1))

    def at(self, q: float) -> tuple[float, float]:
        """(A(q), N(q)) on the present rule."""
        lam = self.lam
        w = 1.0 / (1.0 - q * lam)
        power = self._mean(np.sum(w, axis=1))
        gain = self._mean(np.sum(lam * w, axis=1)) / power
        anisotropy = 0.5 * (self.m * math.log(power / self.m)
                            + self._mean(np.sum(np.log1p(-q * lam), axis=1)))
        return anisotropy, math.sqrt(gain)

    def norm(self, a: float, max_points: int = 2 ** 17) -> tuple[float, float]:
        """(||F||_a, q*) for a > 0."""
        previous = None
        while True:
            end = 1.0 / float(self.lam.max())
            q = brentq(lambda x: self.at(x)[0] - a, 0.0, end * (1.0 - 1e-15),
                       xtol=1e-15 * end, rtol=1e-15, maxiter=200)
            value = self.at(q)[1]
            if previous is not None and abs(value - previous[0]) <= 1e-11 * value and \
                    abs(q - previous[1]) <= 1e-9 * q:
                return value, q
            if self.lam.shape[0] > max_points:
                raise ValueError(f"quadrature of the worst-case spectrum did not converge on "
                                 f"{max_points} points")
            previous = (value, q)
            self._refine()
