"""Mean anisotropy of a sampled sequence, estimated from its spectral density matrix.

THEORY's spectral formula ``A = -(1/4 pi) int ln det(m S(w) / ((1/2 pi) int tr S)) dw`` with
``S`` replaced by Welch's estimate of the m x m cross-spectral density matrix: segments of
length L (periodic Hann window, step L/2), ``S_hat(w_f) = (1/K) sum_k X_k(w_f) X_k(w_f)^H`` on
the L Fourier frequencies, the integrals by the rectangle rule on that grid (exact for
trigonometric polynomials; the real sequence's spectrum is Hermitian-symmetric, so the
one-sided grid is used with weights 1, 2, ..., 2, 1). The normalising power uses the same
``S_hat``, so the window's scale cancels.

Bias treatment, stated:

- *Log bias (corrected).* ``ln det`` is concave, so ``ln det S_hat`` is biased low. For K
  independent segments ``K S_hat`` is complex Wishart, and ``E ln det S_hat = ln det S +
  beta``, ``beta = sum_{i=0}^{m-1} psi(K_eff - i) - m ln K_eff`` (psi the digamma function).
  Overlapping Hann segments are correlated; ``K_eff`` is Welch's equivalent number of
  segments, ``K / (1 + 2 sum_j (1 - j/K) rho_j)`` with ``rho_j`` the squared normalised
  overlap of the window with itself shifted by j steps (0.167^2 ... for Hann at 50 %). The
  estimate is ``A_raw + beta / 2``. This treats every bin as complex Wishart (the bins at
  0 and pi are real, 2 of L bins) and the correlated segments through ``K_eff`` only: both
  approximations leave errors of order ``m^2 / (K L)`` and ``0.1 m^2 / K``.
- *Smoothing bias (not corrected).* Welch's estimate is the spectrum convolved with the
  window's kernel (width about 4 pi / L): it flattens peaks, which lowers the estimate for
  spectra with features narrower than a few bins. Choose L large enough for the sharpest
  peak (a pole of radius rho has a peak of width about 2 (1 - rho)).
- *Mean.* The sample mean is removed first (the formula is for zero-mean signals).

The default segment length is the power of two nearest ``N / 64`` (K about 127), clipped to
[16, 8192]: for N = 2e5, L = 4096.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np
from numpy.lib.stride_tricks import sliding_window_view
from scipy.special import digamma

from moving_slide.errors import BadInput

__all__ = ["AnisotropyEstimate", "estimate_mean_anisotropy", "default_segment"]


@dataclass(frozen=True)
class AnisotropyEstimate:
    """An estimated mean anisotropy and how it was obtained.

    ``value`` = ``raw`` + ``bias_correction`` (module docstring). ``segment``: L;
    ``segments``: K (overlapping); ``effective_segments``: K_eff.
    """

    value: float
    raw: float
    bias_correction: float
    segment: int
    segments: int
    effective_segments: float


def default_segment(n_samples: int) -> int:
    """The power of two nearest N / 64, clipped to [16, 8192] (module docstring).

    Examples
    --------
    >>> default_segment(200_000)
    4096
    """
    target = max(n_samples / 64.0, 1.0)
    return int(min(max(2 ** round(math.log2(target)), 16), 8192))


def _hann(length: int) -> np.ndarray:
    """Periodic Hann window (its shifts by L/2 sum to a constant)."""
    return 0.5 - 0.5 * np.cos(2.0 * np.pi * np.arange(length) / length)


def _effective_segments(window: np.ndarray, step: int, count: int) -> float:
    """Welch's equivalent number of independent segments for overlapping windows."""
    energy = float(np.sum(window ** 2))
    total = 0.0
    for j in range(1, count):
        shift = j * step
        if shift >= window.size:
            break
        rho = (float(np.dot(window[:-shift], window[shift:])) / energy) ** 2
        total += (1.0 - j / count) * rho
    return count / (1.0 + 2.0 * total)


def estimate_mean_anisotropy(samples: np.ndarray, segment: int | None = None
                             ) -> AnisotropyEstimate:
    """Welch estimate of a sequence's mean anisotropy, log bias corrected (module docstring).

    Parameters
    ----------
    samples : ndarray, shape (N,) or (N, m)
        The sequence, one row per sample (a 1-D array is one channel).
    segment : int, optional
        Welch segment length L, even, ``4 <= L <= N / 4`` (at least 7 overlapping segments),
        and giving at least 2 m segments (S_hat invertible, the Wishart correction defined);
        default :func:`default_segment`.

    Returns
    -------
    AnisotropyEstimate

    Examples
    --------
    >>> from synthesis.sampling import sample
    >>> from synthesis.shaping import anisotropic_filter
    >>> f = anisotropic_filter(0.4, 6, rng=np.random.default_rng(0))
    >>> w = sample(f.filter, 200_000, np.random.default_rng(1))
    >>> abs(estimate_mean_anisotropy(w).value - 0.4) < 0.02
    True
    """
    x = np.asarray(samples, dtype=float)
    if x.ndim == 1:
        x = x[:, None]
    if x.ndim != 2 or x.shape[0] == 0 or x.shape[1] == 0:
        raise BadInput(f"samples: must be a non-empty (N,) or (N, m) array, got shape "
                         f"{np.shape(samples)}")
    if not np.all(np.isfinite(x)):
        raise BadInput("samples: entries must be finite (no NaN or inf)")
    N, m = x.shape
    L = default_segment(N) if segment is None else segment
    if isinstance(L, bool) or not isinstance(L, (int, np.integer)) or L % 2:
        raise BadInput(f"segment: must be an even integer, got {segment!r}")
    if not 4 <= L <= N // 4:
        raise BadInput(f"segment: {L} must lie in [4, {N // 4}] (4 <= L <= N / 4 for "
                         f"N = {N})")
    L = int(L)
    step = L // 2
    K = (N - L) // step + 1
    if K < 2 * m:
        raise BadInput(f"segment: {L} gives {K} segments, fewer than 2 m = {2 * m} for "
                         f"{m} channels; use a shorter segment or more samples")
    x = x - x.mean(axis=0)
    window = _hann(L)
    frames = sliding_window_view(x, L, axis=0)[::step]          # (K, m, L)
    spectra = np.fft.rfft(frames * window, axis=2)              # (K, m, L/2 + 1)
    S = np.einsum("kif,kjf->fij", spectra, spectra.conj()) / K  # (L/2 + 1, m, m)
    weights = np.full(L // 2 + 1, 2.0)
    weights[0] = weights[-1] = 1.0                              # sum = L: the full circle
    sign, logdet = np.linalg.slogdet(S)
    if np.any(sign.real <= 0.0):
        raise BadInput("samples: the estimated spectral density is singular at some "
                         "frequency (channels linearly dependent, or a channel constant)")
    power = float(np.dot(weights, np.trace(S, axis1=1, axis2=2).real)) / L
    raw = -0.5 * (float(np.dot(weights, logdet)) / L + m * math.log(m / power))
    K_eff = _effective_segments(window, step, K)
    beta = float(np.sum(digamma(K_eff - np.arange(m)))) - m * math.log(K_eff)
    return AnisotropyEstimate(raw + 0.5 * beta, raw, 0.5 * beta, L, K, K_eff)
