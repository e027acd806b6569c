"""Predicted closed-loop stability of a static gain on the mismatched robot's averaged model."""

import numpy as np
import pytest

from robot import MovingSlide, PlantDifferences, SlideParameters, averaged_model
from robot.stability import (
    along,
    closed_loop_radius,
    largest_stable,
    platform_scale,
    stability_boundary,
)

TS = 0.01


@pytest.fixture(scope="module")
def poses(reference):
    return reference.y[::30], reference.yd[::30]


@pytest.fixture(scope="module")
def gain(slide, poses):
    """A discrete LQR of the nominal averaged model, by value iteration of the Riccati equation
    (not the code under test), with a light velocity weight so that it is fragile."""
    A, B = averaged_model(slide, *poses, TS)
    Q, R = np.diag([1.0, 1.0, 1.0, 0.0, 0.0, 0.0]), 1e-7 * np.eye(4)
    P = Q.copy()
    for _ in range(5000):
        K = -np.linalg.solve(R + B.T @ P @ B, B.T @ P @ A)
        P = Q + A.T @ P @ (A + B @ K)
    return K


def test_radius_is_the_largest_closed_loop_pole_of_the_mismatched_averaged_model(slide, poses, gain):
    heavy = MovingSlide(differences=PlantDifferences(payload_mass=1.0))
    A, B = averaged_model(heavy, *poses, TS)
    poles = np.roots(np.poly(A + B @ gain))                  # characteristic polynomial, not eigvals
    assert closed_loop_radius(heavy, gain, *poses, TS) == pytest.approx(np.abs(poles).max(), rel=1e-8)
    assert closed_loop_radius(slide, gain, *poses, TS) < 1.0


def test_boundary_straddles_radius_one(slide, poses, gain):
    params = SlideParameters()
    path = along("mass_scale")
    edge = largest_stable(params, gain, *poses, TS, path, 1.0, 0.1, steps=9, tolerance=1e-5)
    assert edge is not None and 0.1 < edge < 1.0
    inside = closed_loop_radius(MovingSlide(params, path(edge + 1e-5)), gain, *poses, TS)
    outside = closed_loop_radius(MovingSlide(params, path(edge - 1e-5)), gain, *poses, TS)
    assert inside < 1.0 <= outside
    assert stability_boundary(params, gain, *poses, TS, path, 1.0, 0.1, tolerance=1e-5) == pytest.approx(edge, abs=2e-5)


def test_platform_scale_is_a_platform_of_that_mass_and_inertia(poses):
    params = SlideParameters()
    lighter = MovingSlide(params, platform_scale(params)(0.9))
    direct = MovingSlide(SlideParameters(platform_mass=0.9 * params.platform_mass,
                                         platform_inertia=0.9 * params.platform_inertia))
    for a, b in zip(averaged_model(lighter, *poses, TS), averaged_model(direct, *poses, TS)):
        assert np.allclose(a, b, rtol=1e-11, atol=1e-15)


def test_stable_all_the_way_gives_none_and_bad_brackets_are_rejected(poses, gain):
    params = SlideParameters()
    assert largest_stable(params, gain, *poses, TS, along("payload_mass"), 0.0, 0.5, steps=2) is None
    with pytest.raises(ValueError, match="do not bracket the boundary"):
        stability_boundary(params, gain, *poses, TS, along("payload_mass"), 0.0, 0.5)
    with pytest.raises(ValueError, match=r"Kx has shape \(4, 3\)"):
        closed_loop_radius(MovingSlide(), gain[:, :3], *poses, TS)
    with pytest.raises(ValueError, match="key = 'randomise'"):
        along("randomise")
