"""H2, H-infinity and anisotropic state-feedback designs on the paper plant, verified
independently (LQR, closed-loop norms, Riccati bisection, local optimality, tracking)."""

from __future__ import annotations

import math

import numpy as np
import pytest
import scipy.linalg as sla

from synthesis.plant import GeneralisedPlant, paper_plant
from synthesis.statefbk import SynthesisError, SynthesisResult, anisotropic_design, closed_loop, h2_design, hinf_design
from synthesis.sysnorm import anisotropic_norm, h2_norm, hinf_norm, hinf_norm_riccati

WEIGHTS = {"identical": (5e-2, 1e-4), "best": (0.7, 5e-5)}
A_LEVEL = 0.25


@pytest.fixture(scope="module", params=sorted(WEIGHTS))
def designs(request: pytest.FixtureRequest) -> tuple[GeneralisedPlant, dict[str, SynthesisResult]]:
    plant = paper_plant(*WEIGHTS[request.param])
    return plant, {"h2": h2_design(plant, A_LEVEL), "hinf": hinf_design(plant, A_LEVEL),
                   "anisotropic": anisotropic_design(plant, A_LEVEL)}


def lqr_gain(plant: GeneralisedPlant) -> np.ndarray:
    Q, R = plant.C_zx.T @ plant.C_zx, plant.D_zu.T @ plant.D_zu
    X = sla.solve_discrete_are(plant.A, plant.B, Q, R)
    return -np.linalg.solve(R + plant.B.T @ X @ plant.B, plant.B.T @ X @ plant.A)


def test_result_shapes_and_status(designs) -> None:
    _, results = designs
    for method, result in results.items():
        assert result.method == method
        assert result.Kx.shape == (4, 6) and result.Kr.shape == (4, 3)
        assert result.status == "optimal"
        assert 0 < result.iterations <= 40
        assert set(result.norms) == {"h2", "hinf", "anisotropic"}


def test_h2_design_is_the_lqr_gain(designs) -> None:
    plant, results = designs
    K = lqr_gain(plant)
    result = results["h2"]
    assert np.linalg.norm(result.Kx - K) / np.linalg.norm(K) <= 1e-4
    assert result.gamma == pytest.approx(h2_norm(closed_loop(plant, result.Kx)), rel=1e-6)
    assert result.gamma == pytest.approx(h2_norm(closed_loop(plant, K)), rel=1e-6)


def test_hinf_gamma_is_closed_loop_norm_by_two_methods(designs) -> None:
    plant, results = designs
    result = results["hinf"]
    cl = closed_loop(plant, result.Kx)
    assert result.gamma == pytest.approx(hinf_norm(cl)[0], rel=1e-4)
    assert result.gamma == pytest.approx(hinf_norm_riccati(cl), rel=1e-4)
    assert result.norms["hinf"] == pytest.approx(hinf_norm(cl)[0], rel=1e-12)


def test_anisotropic_gamma_is_closed_loop_norm_and_beats_h2_and_hinf(designs) -> None:
    plant, results = designs
    result = results["anisotropic"]
    cl = closed_loop(plant, result.Kx)
    assert result.gamma == pytest.approx(anisotropic_norm(cl, A_LEVEL).value, rel=1e-5)
    for other in ("h2", "hinf"):
        assert results[other].norms["anisotropic"] >= result.gamma * (1 - 1e-6)
    # and the H2 / H-inf designs are optimal for their own norms
    assert results["h2"].norms["h2"] <= result.norms["h2"] * (1 + 1e-6)
    assert results["hinf"].norms["hinf"] <= result.norms["hinf"] * (1 + 1e-6)


@pytest.mark.parametrize("method", ["h2", "hinf", "anisotropic"])
def test_designs_are_locally_optimal(designs, method: str) -> None:
    """Random relative perturbations of the gain never lower the norm it minimised."""
    plant, results = designs
    result = results[method]
    rng = np.random.default_rng(7)
    key = {"h2": "h2", "hinf": "hinf", "anisotropic": "anisotropic"}[method]
    for _ in range(6):
        K = result.Kx * (1 + 1e-2 * rng.standard_normal(result.Kx.shape))
        cl = closed_loop(plant, K)
        value = {"h2": lambda cl=cl: h2_norm(cl), "hinf": lambda cl=cl: hinf_norm(cl)[0],
                 "anisotropic": lambda cl=cl: anisotropic_norm(cl, A_LEVEL).value}[key]()
        assert value >= result.norms[key] * (1 - 1e-6)


@pytest.mark.parametrize("method", ["h2", "hinf", "anisotropic"])
def test_tracking_is_stable_with_unit_dc_gain(designs, method: str) -> None:
    plant, results = designs
    result = results[method]
    A_cl = plant.A + plant.B @ result.Kx
    assert np.abs(np.linalg.eigvals(A_cl)).max() < 1.0
    dc = plant.C @ np.linalg.solve(np.eye(6) - A_cl, plant.B @ result.Kr)
    np.testing.assert_allclose(dc, np.eye(3), atol=1e-9)
    np.testing.assert_allclose(result.Kr, -result.Kx @ np.eye(6, 3), atol=1e-9)  # ERRATA 6


def test_anisotropic_design_moves_from_h2_to_hinf() -> None:
    plant = paper_plant()
    h2, hinf = h2_design(plant), hinf_design(plant)
    m = plant.m_w
    small = [anisotropic_design(plant, a) for a in (1e-2, 1e-3, 1e-4)]
    distances = [np.linalg.norm(r.Kx - h2.Kx) / np.linalg.norm(h2.Kx) for r in small]
    assert distances[0] > distances[1] > distances[2]
    assert distances[2] < 0.03
    assert small[-1].gamma == pytest.approx(h2.gamma / math.sqrt(m), rel=0.02)
    zero = anisotropic_design(plant, 0.0)
    assert zero.gamma == pytest.approx(h2.gamma / math.sqrt(m), rel=1e-9)
    np.testing.assert_allclose(zero.Kx, h2.Kx, rtol=1e-9)
    large = [anisotropic_design(plant, a) for a in (2.0, 5.0, 20.0)]
    gaps = [hinf.gamma - r.gamma for r in large]
    assert all(g >= -1e-6 * hinf.gamma for g in gaps)
    assert gaps[0] > gaps[1] > gaps[2]
    assert gaps[2] <= 1e-3 * hinf.gamma
    assert large[-1].norms["hinf"] == pytest.approx(hinf.gamma, rel=1e-3)


def test_user_matrices_and_matrix_weights() -> None:
    """A SISO double integrator with matrix weights: H2 design is its LQR gain."""
    Ts = 0.1
    plant = GeneralisedPlant(A=np.array([[1.0, Ts], [0.0, 1.0]]), B=np.array([[Ts ** 2 / 2], [Ts]]),
                             B_xw=np.eye(2), C=np.array([[1.0, 0.0]]), Qy=np.array([[2.0]]),
                             Qu=0.5, Ts=Ts)
    result = h2_design(plant)
    assert np.linalg.norm(result.Kx - lqr_gain(plant)) / np.linalg.norm(lqr_gain(plant)) < 1e-4
    aniso = anisotropic_design(plant, 1.0)
    cl = closed_loop(plant, aniso.Kx)
    assert aniso.gamma == pytest.approx(anisotropic_norm(cl, 1.0).value, rel=1e-5)


@pytest.mark.parametrize("a", [-1.0, math.nan, math.inf])
def test_bad_level_is_rejected(a: float) -> None:
    with pytest.raises(ValueError, match="a: mean anisotropy level must be finite and >= 0"):
        anisotropic_design(paper_plant(), a)


def test_uncontrollable_unstable_mode_is_infeasible() -> None:
    plant = GeneralisedPlant(A=np.diag([1.1, 0.5]), B=np.array([[0.0], [1.0]]), B_xw=np.eye(2),
                             C=np.array([[0.0, 1.0]]), Qy=1.0, Qu=1.0, Ts=0.01)
    for design in (h2_design, hinf_design, lambda p: anisotropic_design(p, 0.5)):
        with pytest.raises(SynthesisError, match="infeasible.*not stabilisable"):
            design(plant)
    # a failed synthesis is not bad input (exit 4, not 2): no ValueError, so that no
    # `except ValueError` for bad settings swallows it
    assert not issubclass(SynthesisError, ValueError)


def test_too_large_level_is_a_clear_error() -> None:
    with pytest.raises(SynthesisError, match="approaches hinf_design|too large"):
        anisotropic_design(paper_plant(), 500.0)


@pytest.mark.parametrize("method", ["h2", "hinf", "anisotropic"])
def test_tracking_gain_for_a_plant_that_needs_input_at_rest(method: str) -> None:
    """A damped plant holds y = r only with u = F r != 0: Kr = F - Kx E keeps DC gain 1."""
    plant = GeneralisedPlant(A=np.array([[0.95, 0.1], [0.0, 0.9]]), B=np.array([[0.0], [1.0]]),
                             B_xw=np.eye(2), C=np.array([[1.0, 0.0]]), Qy=1.0, Qu=0.1, Ts=0.1)
    np.testing.assert_allclose(plant.E, [[1.0], [0.5]], atol=1e-12)
    np.testing.assert_allclose(plant.F, [[0.05]], atol=1e-12)
    result = {"h2": h2_design, "hinf": hinf_design,
              "anisotropic": lambda p: anisotropic_design(p, 0.5)}[method](plant)
    A_cl = plant.A + plant.B @ result.Kx
    dc = plant.C @ np.linalg.solve(np.eye(2) - A_cl, plant.B @ result.Kr)
    np.testing.assert_allclose(dc, [[1.0]], atol=1e-10)


def test_hinf_pencil_and_riccati_are_cross_checked(monkeypatch: pytest.MonkeyPatch) -> None:
    """A pencil value the Riccati test does not confirm fails verification at once, with
    both values in the message; on the paper plant the two agree to HINF_AGREEMENT."""
    from synthesis import statefbk
    plant = paper_plant()
    cl = closed_loop(plant, hinf_design(plant).Kx)
    value = hinf_norm(cl)[0]
    assert abs(hinf_norm_riccati(cl) - value) <= statefbk.HINF_AGREEMENT * value
    calls = []

    def disagreeing(sys, pencil: float, rtol: float) -> float:
        calls.append(rtol)
        return 1.01 * pencil
    monkeypatch.setattr(statefbk, "riccati_disagrees", disagreeing)
    with pytest.raises(SynthesisError, match=r"^hinf: no verified gain for a = 0.25: the closed "
                       r"loop's H-infinity norm is not confirmed: symplectic pencil "
                       r"(\S+), Riccati bisection (\S+) \(relative 1.00e-02, required <= 1e-06\)$"):
        hinf_design(plant)
    assert calls == [statefbk.HINF_AGREEMENT]   # not retried: the closed loop is the problem


@pytest.mark.parametrize(("method", "a"), [("h2", 40.0), ("hinf", 500.0), ("anisotropic", 40.0)])
def test_unresolved_anisotropic_norm_is_never_a_silent_pass(method: str, a: float) -> None:
    """Where the closed loop's anisotropic norm is only known as an interval, every design
    (each reports it at its a; the anisotropic one is verified by it) says so."""
    design_of = {"h2": h2_design, "hinf": hinf_design, "anisotropic": anisotropic_design}
    with pytest.raises(SynthesisError, match=rf"^{method}: no verified gain for a = {a}: a: "
                       rf"{a} is too large .* unresolved, it lies in \[\S+, \S+\]"):
        design_of[method](paper_plant(), a)
