"""Linear test plants for the controllers: the paper's averaged model (eqs. 39-41, ERRATA 1)."""

from __future__ import annotations

from collections.abc import Callable

import numpy as np
import pytest

from synthesis.plant import PAPER_A, PAPER_B  # eqs. 39-40 with ERRATA 1, the one copy


@pytest.fixture
def paper_model() -> tuple[np.ndarray, np.ndarray]:
    return PAPER_A, PAPER_B


@pytest.fixture
def paper_linearise() -> Callable:
    """`linearise` of the linear paper plant: the same (A, B) at every state."""
    return lambda y, yd: (PAPER_A, PAPER_B)


@pytest.fixture
def random_model() -> tuple[np.ndarray, np.ndarray]:
    """A random (6, 6), (6, 4) pair with spectral radius 0.98."""
    rng = np.random.default_rng(7)
    A = rng.standard_normal((6, 6))
    A *= 0.98 / max(abs(np.linalg.eigvals(A)))
    return A, rng.standard_normal((6, 4))


def window(reference: np.ndarray, k: int, horizon: int) -> np.ndarray:
    """(r_k, ..., r_{k+horizon}), padded with the final pose past the end."""
    return reference[np.minimum(np.arange(k, k + horizon + 1), len(reference) - 1)]


@pytest.fixture
def simulate() -> Callable:
    """Closed loop of a controller on the linear paper plant; optional measurement noise std per step."""

    def run(controller, reference, noise_std=None, seed=0):
        rng = np.random.default_rng(seed)
        x = np.zeros(6)
        ys, us, qs = [], [], []
        for k in range(len(reference)):
            measured = x if noise_std is None else x + noise_std[k] * rng.standard_normal(6)
            u = controller.step(measured, window(reference, k, controller.horizon))
            ys.append(x[:3].copy())
            us.append(u)
            qs.append(controller.diagnostics().get("q_y_x", np.nan))
            x = PAPER_A @ x + PAPER_B @ u
        return np.array(ys), np.array(us), np.array(qs)

    return run
