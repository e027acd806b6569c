"""Online tuning of Q_y (eqs. 21-22): lowered when the noise grows, restored after, bounded."""

from __future__ import annotations

import numpy as np
import pytest

from controllers import MPC, MPCSettings, TunedMPC, TunedMPCSettings, measurement_noise_error_std

SIGMA = 5e-5                                       # nominal measurement noise std (V-B)


def noise_profile(steps: int = 400) -> np.ndarray:
    """SIGMA on every state, ten times larger in steps 100-199 (1.0-2.0 s)."""
    std = np.full(steps, SIGMA)
    std[100:200] *= 10.0
    return std


def run_tuned(simulate, paper_model, **tuning):
    settings = TunedMPCSettings(nominal_error_std=measurement_noise_error_std(SIGMA, paper_model[0]), **tuning)
    controller = TunedMPC(settings, lambda y, yd: paper_model)
    reference = np.tile([0.01, -0.02, 0.05], (400, 1))
    return controller, simulate(controller, reference, noise_std=noise_profile(), seed=3)


def test_nominal_error_std_of_the_paper_noise(paper_model):
    assert measurement_noise_error_std(SIGMA, paper_model[0]) == pytest.approx(SIGMA * np.sqrt(2.0001), rel=1e-4)
    # not given: the paper's noise through the near-double integrator at the settings' Ts
    alone = TunedMPC(TunedMPCSettings(), lambda y, yd: paper_model)
    assert alone.nominal_error_std == pytest.approx(SIGMA * np.sqrt(2.0001), rel=1e-4)
    assert TunedMPCSettings(Ts=0.1).nominal == pytest.approx(SIGMA * np.sqrt(2.01), rel=1e-12)


def test_q_y_follows_inverse_noise_std(simulate, paper_model):
    """Wide bounds: Q_y ~ C_y^(-1/2), so ten times the noise std gives a tenth of q_nom."""
    _, (_, _, q) = run_tuned(simulate, paper_model, q_y_min=1e-3, q_y_max=0.5)
    assert np.median(q[50:100]) == pytest.approx(0.05, rel=0.1)        # nominal noise: identical settings
    assert np.median(q[150:200]) == pytest.approx(0.005, rel=0.15)     # noise x10: weight / 10
    assert np.median(q[300:400]) == pytest.approx(0.05, rel=0.1)       # back to nominal
    assert q[150:200].max() < 0.01 < 0.03 < q[300:400].min()


def test_q_y_is_clipped_to_its_bounds(simulate, paper_model):
    controller, (_, _, q) = run_tuned(simulate, paper_model, q_y_min=0.008, q_y_max=0.06)
    assert q.min() == pytest.approx(0.008, abs=0) and q.max() <= 0.06
    assert np.mean(q[150:200] == 0.008) > 0.9
    d = controller.diagnostics()
    assert set(d) == {"q_y_x", "q_y_y", "q_y_psi", "prediction_error_std"}
    assert all(0.008 <= d[k] <= 0.06 for k in ("q_y_x", "q_y_y", "q_y_psi"))


def test_tuning_smooths_control_in_the_noise_burst(simulate, paper_model):
    _, (_, u_tuned, _) = run_tuned(simulate, paper_model)
    reference = np.tile([0.01, -0.02, 0.05], (400, 1))
    _, u_fixed, _ = simulate(MPC(MPCSettings(), lambda y, yd: paper_model), reference,
                             noise_std=noise_profile(), seed=3)
    rough = lambda u: np.std(np.diff(u[150:200], axis=0))   # noqa: E731
    assert rough(u_tuned) < 0.15 * rough(u_fixed)


def test_untuned_start_and_reset_equal_plain_mpc(paper_model):
    """Before any prediction error is seen (and after reset) the law is the identical-settings MPC."""
    linearise = lambda y, yd: paper_model                   # noqa: E731
    tuned, plain = TunedMPC(TunedMPCSettings(), linearise), MPC(MPCSettings(), linearise)
    x, r = np.full(6, 1e-3), np.full((2, 3), 0.01)
    np.testing.assert_allclose(tuned.step(x, r), plain.step(x, r), rtol=1e-12)
    tuned.step(x + 1e-3, r)                                 # large prediction error: q_y drops
    assert tuned.diagnostics()["q_y_x"] < 0.05
    tuned.reset()
    assert tuned.diagnostics()["q_y_x"] == 0.05
    np.testing.assert_allclose(tuned.step(x, r), plain.step(x, r), rtol=1e-12)


def test_eq22_law_gives_the_inverse_variance(simulate, paper_model):
    """weight_law "eq22" (Q_y ~ C_y^-1 on the square-root weight): ten times the noise std gives
    a hundredth of q_nom; the general path with the default law equals the fast one."""
    _, (_, _, q) = run_tuned(simulate, paper_model, q_y_min=1e-4, q_y_max=0.5, weight_law="eq22")
    assert np.median(q[50:100]) == pytest.approx(0.05, rel=0.2)
    assert np.median(q[150:200]) == pytest.approx(0.0005, rel=0.3)


def test_full_covariance_weight_is_the_matrix_function(paper_model):
    """covariance "full": Q_y = q_nom (sigma^2 C_y^-1)^(1/2) of the whole C_y, clipped on its
    eigenvalues; with uncorrelated errors its diagonal is the diagonal law's."""
    settings = TunedMPCSettings(nominal_error_std=1e-4, covariance="full", q_y_min=1e-4, q_y_max=10.0)
    tuned = TunedMPC(settings, lambda y, yd: paper_model)
    rng = np.random.default_rng(2)
    mix = np.array([[1.0, 0.0, 0.0], [0.9, 0.4, 0.0], [0.0, 0.0, 2.0]]) * 1e-4
    for _ in range(400):
        tuned._update(mix @ rng.standard_normal(3))
    C = tuned._covariance
    values, vectors = np.linalg.eigh(C)
    expected = (vectors * (0.05 * 1e-4 / np.sqrt(values))) @ vectors.T
    np.testing.assert_allclose(tuned._Q, expected, rtol=1e-12)
    assert abs(tuned._Q[0, 1]) > 0.1 * tuned._Q[0, 0]            # correlated errors turn the weight
    diagonal = TunedMPC(TunedMPCSettings(nominal_error_std=1e-4), lambda y, yd: paper_model)
    general = TunedMPC(TunedMPCSettings(nominal_error_std=1e-4, weight_law="sqrt"), lambda y, yd: paper_model)
    for _ in range(50):
        e = 1e-4 * rng.standard_normal(3)
        diagonal._update(e)
        general._update_general(e)
    np.testing.assert_allclose(general._q, diagonal._q, rtol=1e-12)
    with pytest.raises(ValueError, match="weight_law = 'cube': must be one of sqrt, eq22"):
        TunedMPCSettings(weight_law="cube")


def test_affine_model_prediction_includes_its_drift(paper_model):
    """model = "jacobian": yhat_{k+1} = C (A x_k + B u_k + d_k). On a plant with that drift the
    prediction is exact, the error stays 0 and Q_y rises to q_y_max; without d it would not."""
    A, B = paper_model
    d0 = np.array([2e-4, -1e-4, 3e-4, 0.0, 0.0, 0.0])
    tuned = TunedMPC(TunedMPCSettings(model="jacobian"),
                     lambda y, yd, u: (A, B, A @ np.r_[y, yd] + B @ u + d0))
    x, r = np.zeros(6), np.tile([0.01, -0.02, 0.05], (2, 1))
    for _ in range(200):
        u = tuned.step(x, r)
        x = A @ x + B @ u + d0
    d, t = tuned.diagnostics(), TunedMPCSettings()
    # every e_k = 0: the estimate only forgets its nominal start, 199 updates
    assert d["prediction_error_std"] == pytest.approx(t.nominal * t.forgetting ** (199 / 2), rel=1e-9)
    assert d["q_y_x"] == d["q_y_y"] == d["q_y_psi"] == TunedMPCSettings().q_y_max


def test_per_channel_nominal_error_std_against_monte_carlo(paper_model):
    """One std per state: the RMS std of e_k = C n_k - C A n_{k-1} against a sampled estimate;
    six equal stds give the one-number rule."""
    A = paper_model[0]
    sigma = np.array([5e-5, 2e-5, 1e-4, 3e-4, 1e-4, 5e-4])
    rng = np.random.default_rng(7)
    n = sigma * rng.standard_normal((200_001, 6))
    e = n[1:, :3] - n[:-1] @ A[:3].T
    sampled = np.sqrt(np.mean(e**2))
    assert measurement_noise_error_std(tuple(sigma), A) == pytest.approx(sampled, rel=0.01)
    assert measurement_noise_error_std((SIGMA,) * 6, A) == pytest.approx(measurement_noise_error_std(SIGMA, A),
                                                                         rel=1e-12)
