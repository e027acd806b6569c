"""The generalised plant (eqs. 1-3, 13) and the paper instance (eqs. 39-41, ERRATA 1)."""

from __future__ import annotations

import math

import numpy as np
import pytest

from synthesis.plant import PAPER_B, GeneralisedPlant, paper_plant


def test_paper_plant_matrices_and_b_fix() -> None:
    plant = paper_plant()
    assert (plant.n_x, plant.m_u, plant.m_w, plant.m_y, plant.m_z) == (6, 4, 6, 3, 7)
    assert plant.B[4, 1] == -0.010626  # ERRATA 1 (printed -0.016626)
    # zero-order-hold double integrator: position rows = Ts/2 x velocity rows
    np.testing.assert_allclose(PAPER_B[:3], 0.005 * PAPER_B[3:], atol=4e-5 * 0.011 + 1e-7)
    np.testing.assert_array_equal(plant.C, np.eye(3, 6))
    np.testing.assert_array_equal(plant.B_xw, np.eye(6))
    assert plant.Ts == 0.01


def test_controlled_output_matrices_eq13() -> None:
    plant = paper_plant(qy=0.7, qu=5e-5)
    np.testing.assert_array_equal(plant.C_zx, np.vstack([0.7 * np.eye(3, 6), np.zeros((4, 6))]))
    np.testing.assert_array_equal(plant.D_zr, np.vstack([-0.7 * np.eye(3), np.zeros((4, 3))]))
    np.testing.assert_array_equal(plant.D_zu, np.vstack([np.zeros((3, 4)), 5e-5 * np.eye(4)]))
    # z = C_zx x + D_zr r + D_zu u is the weighted tracking error and input (eq. 9)
    x, r, u = np.arange(6.0), np.array([1.0, -2.0, 0.5]), np.ones(4)
    z = plant.C_zx @ x + plant.D_zr @ r + plant.D_zu @ u
    np.testing.assert_allclose(z, np.concatenate([0.7 * (x[:3] - r), 5e-5 * u]))


def test_rest_at_reference_is_erratum_6_map() -> None:
    plant = paper_plant()
    np.testing.assert_allclose(plant.E, np.eye(6, 3), atol=1e-12)
    np.testing.assert_allclose(plant.F, 0.0, atol=1e-12)
    Kx = np.arange(24.0).reshape(4, 6)
    np.testing.assert_allclose(plant.tracking_gain(Kx), -Kx[:, :3], atol=1e-9)


def test_matrix_weights_and_user_matrices() -> None:
    Qy = np.diag([1.0, 2.0, 3.0])
    plant = paper_plant(qy=Qy, qu=1e-3, A=np.eye(6), B=PAPER_B)
    np.testing.assert_array_equal(plant.Qy, Qy)
    np.testing.assert_array_equal(plant.Qu, 1e-3 * np.eye(4))


@pytest.mark.parametrize(("kwargs", "message"), [
    # the square-root weight rule the controllers share (moving_slide.checks)
    ({"Qy": 0.0}, r"Qy = 0.0: must be a finite scalar > 0 or a symmetric positive-definite \(3, 3\)"),
    ({"Qu": -1e-4}, "Qu = -0.0001: must be a finite scalar > 0"),
    ({"Qy": math.nan}, "Qy = nan: must be a finite scalar > 0"),
    ({"Qu": np.diag([1.0, 1.0, 1.0, -1.0])}, r"Qu = .*symmetric positive-definite \(4, 4\) matrix"),
    ({"Qy": np.ones((2, 2))}, r"Qy = \[\[1.0, 1.0\], \[1.0, 1.0\]\]: .*\(3, 3\) matrix"),
    ({"B": np.ones((5, 4))}, "B: must have 6 rows"),
    ({"A": np.ones((6, 5))}, "A: must be square"),
    ({"A": np.full((6, 6), np.inf)}, "A: entries must be finite"),
    ({"C": np.ones((3, 5))}, r"C: must be \(m_y, 6\)"),
    ({"B_xw": np.ones((4, 6))}, "B_xw: must have 6 rows"),
    ({"Ts": 0.0}, "Ts: must be finite and > 0"),
])
def test_bad_plant_names_field_and_range(kwargs: dict, message: str) -> None:
    base = paper_plant()
    fields = {"A": base.A, "B": base.B, "B_xw": base.B_xw, "C": base.C, "Qy": 0.05,
              "Qu": 1e-4, "Ts": 0.01}
    fields.update(kwargs)
    with pytest.raises(ValueError, match=message):
        GeneralisedPlant(**fields)


def test_plant_that_cannot_hold_a_reference_is_rejected() -> None:
    # y = x2 but no input reaches the state: no equilibrium with y = r
    with pytest.raises(ValueError, match="tracking is impossible"):
        GeneralisedPlant(A=np.diag([0.5, 0.5]), B=np.zeros((2, 1)), B_xw=np.eye(2),
                         C=np.array([[0.0, 1.0]]), Qy=1.0, Qu=1.0, Ts=0.1)


def test_plant_is_frozen() -> None:
    plant = paper_plant()
    with pytest.raises(AttributeError):
        plant.Ts = 1.0  # type: ignore[misc]
    with pytest.raises(ValueError):
        plant.A[0, 0] = 2.0
