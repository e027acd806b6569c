"""Static law u = Kx x + Kr r_k (eq. 5)."""

from __future__ import annotations

import numpy as np
import pytest

from controllers import Controller, StaticFeedback


def test_static_feedback_law():
    Kx = np.arange(24.0).reshape(4, 6)
    Kr = -np.arange(12.0).reshape(4, 3)
    law = StaticFeedback("H2", Kx, Kr)
    x, r = np.linspace(-1, 1, 6), np.array([[0.5, -0.25, 2.0]])
    assert isinstance(law, Controller) and law.horizon == 0 and law.name == "H2"
    np.testing.assert_array_equal(law.step(x, r), Kx @ x + Kr @ r[0])
    assert law.diagnostics() == {}
    Kx[0, 0] = 1e9                                                        # copied, not aliased
    assert law.Kx[0, 0] == 0.0


@pytest.mark.parametrize("Kx, Kr, match", [
    (np.zeros((4, 5)), np.zeros((4, 3)), r"Kx has shape \(4, 5\): must be a finite \(4, 6\)"),
    (np.zeros((4, 6)), np.zeros((3, 4)), r"Kr has shape \(3, 4\): must be a finite \(4, 3\)"),
    (np.full((4, 6), np.nan), np.zeros((4, 3)), r"Kx .* must be a finite \(4, 6\)"),
])
def test_static_feedback_rejects_bad_gains(Kx, Kr, match):
    with pytest.raises(ValueError, match=match):
        StaticFeedback("bad", Kx, Kr)


def test_reference_lead_acts_on_the_next_reference():
    """lead 1: u_k = Kx x_k + Kr r_{k+1}, the timing of the MPC without preview."""
    rng = np.random.default_rng(0)
    Kx, Kr = rng.standard_normal((4, 6)), rng.standard_normal((4, 3))
    now, ahead = StaticFeedback("now", Kx, Kr), StaticFeedback("ahead", Kx, Kr, lead=1)
    x, r = rng.standard_normal(6), rng.standard_normal((2, 3))
    assert (now.horizon, ahead.horizon) == (0, 1)
    np.testing.assert_array_equal(ahead.step(x, r), now.step(x, r[1:]))
    with pytest.raises(ValueError, match="lead = 2: must be 0 or 1"):
        StaticFeedback("x", Kx, Kr, lead=2)
