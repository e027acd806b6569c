"""Shared robot fixtures: one model, one plant, random consistent states across the S."""

from __future__ import annotations

import numpy as np
import pytest

from robot import MovingSlide, MujocoPlant
from scenarios.definition.trajectory import STrajectory


@pytest.fixture(scope="session")
def slide() -> MovingSlide:
    return MovingSlide()


@pytest.fixture(scope="session")
def plant(slide: MovingSlide) -> MujocoPlant:
    return MujocoPlant(slide)


@pytest.fixture(scope="session")
def reference():
    return STrajectory().sample(0.01)


@pytest.fixture(scope="session")
def random_states(reference):
    """(y, yd) pairs: poses in the S's bounding box (psi +-0.05 rad), velocities up to the
    S's peak speed per axis (psi' up to 0.3 rad/s for tracking deviations)."""
    rng = np.random.default_rng(7)
    low, high = reference.y[:, :2].min(axis=0), reference.y[:, :2].max(axis=0)
    vmax = np.abs(reference.yd[:, :2]).max()
    states = []
    for _ in range(200):
        y = np.r_[rng.uniform(low, high), rng.uniform(-0.05, 0.05)]
        yd = np.r_[rng.uniform(-vmax, vmax, 2), rng.uniform(-0.3, 0.3)]
        states.append((y, yd))
    return states
