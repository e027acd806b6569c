"""Attenuation on the linear paper plant: the issue's three identities and its hand figures.

Sampling error: every measured power gain comes with its batch-means 95 % interval; a
measured gain "equals" a norm when the norm lies in that interval and the two agree within
1 % (N = 2e5); "does not exceed" means the interval's lower end is at most the norm. The
exact gains ||T G||_2 / ||G||_2 are checked against the same statements to 1e-9.
"""

from __future__ import annotations

import math

import numpy as np
import pytest

from synthesis.attenuation import (
    DESIGNS,
    DisturbanceSpec,
    _drive,
    _fan_out,
    compare_designs,
    compare_loops,
    design_gains,
    power_gain,
    sweep_worst_case,
)
from synthesis.plant import paper_plant
from synthesis.sampling import sample
from synthesis.shaping import anisotropic_filter
from synthesis.statefbk import closed_loop
from synthesis.sysnorm import StateSpace, h2_norm

N = 200_000
WEIGHTS = {"identical": (0.05, 1e-4), "best": (0.7, 5e-5)}


@pytest.fixture(scope="module")
def designs() -> dict[str, tuple]:
    """(plant, gains) of each weight set, the anisotropic design at a = 0.25."""
    out = {}
    for name, (qy, qu) in WEIGHTS.items():
        plant = paper_plant(qy, qu)
        out[name] = (plant, design_gains(plant, 0.25))
    return out


def within(result, value: float, rel: float = 0.01) -> bool:
    lo, hi = result.power_gain_ci95
    return lo <= value <= hi and abs(result.power_gain / value - 1.0) <= rel


@pytest.mark.parametrize("weights", list(WEIGHTS))
def test_white_noise_gain_is_h2_norm_over_sqrt_mw(designs, weights: str) -> None:
    plant, gains = designs[weights]
    c = compare_designs(plant, "white", 0.25, N, seed=1, gains=gains)
    assert c.disturbance.mean_anisotropy == 0.0
    assert abs(c.disturbance.estimated_mean_anisotropy) < 0.01
    for name, r in c.designs.items():
        target = r.h2_norm / math.sqrt(plant.m_w)
        assert r.anisotropic_norm == pytest.approx(target, rel=1e-12)   # ||T||_0
        assert r.expected_power_gain == pytest.approx(target, rel=1e-12)
        assert within(r, target), name
    assert c.best() == "h2"   # H2 attenuates white noise best, as it must


@pytest.mark.parametrize("weights, source", [
    *(("identical", source) for source in DESIGNS), ("best", "anisotropic"),
    *(pytest.param("best", source, marks=pytest.mark.slow) for source in ("h2", "hinf"))])
def test_worst_case_gain_is_the_anisotropic_norm_and_bounds_all(designs, weights: str,
                                                                source: str) -> None:
    plant, gains = designs[weights]
    c = compare_designs(plant, f"worst-case:{source}", 0.25, N, seed=2, gains=gains)
    assert c.disturbance.mean_anisotropy == pytest.approx(0.25, rel=1e-8)
    assert abs(c.disturbance.estimated_mean_anisotropy - 0.25) < 0.02
    own = c.designs[source]
    assert own.expected_power_gain == pytest.approx(own.anisotropic_norm, rel=1e-8)
    assert within(own, own.anisotropic_norm)
    for r in c.designs.values():   # no loop beats its own norm at the disturbance's level
        assert r.expected_power_gain <= r.anisotropic_norm * (1 + 1e-9)
        assert r.power_gain_ci95[0] <= r.anisotropic_norm
        assert r.hinf_norm >= r.anisotropic_norm >= r.h2_norm / math.sqrt(plant.m_w)


def test_coloured_disturbance_never_beats_the_norm(designs) -> None:
    plant, gains = designs["identical"]
    for level, seed in ((0.25, 3), (1.0, 4)):
        c = compare_designs(plant, DisturbanceSpec("anisotropic", level), 0.25, N, seed=seed,
                            gains=gains)
        assert c.disturbance.mean_anisotropy == pytest.approx(level, rel=1e-10)
        assert abs(c.disturbance.estimated_mean_anisotropy - level) < 0.02
        for r in c.designs.values():
            assert r.expected_power_gain <= r.anisotropic_norm * (1 + 1e-9)
            assert r.power_gain_ci95[0] <= r.anisotropic_norm
            assert within(r, r.expected_power_gain)


def test_a_given_shaping_filter_drives_the_loops(designs) -> None:
    plant, gains = designs["identical"]
    loops = {name: closed_loop(plant, gains[name]) for name in DESIGNS}
    shape = StateSpace(0.8 * np.eye(6), np.eye(6), 0.5 * np.eye(6), np.eye(6), plant.Ts)
    f = anisotropic_filter(0.5, shape=shape)
    c = compare_loops(loops, f, 20_000, seed=1)
    assert (c.disturbance.kind, c.disturbance.spec) == ("anisotropic", "anisotropic:0.5")
    assert c.disturbance.mean_anisotropy == pytest.approx(0.5, rel=1e-10)
    for r in c.designs.values():
        assert r.level == 0.5 and r.expected_power_gain <= r.anisotropic_norm
    with pytest.raises(ValueError, match="disturbance: has 2 channels, the loops take 6"):
        compare_loops(loops, anisotropic_filter(0.5, 2, rng=np.random.default_rng(0)), 1000)


def test_issue_hand_figures_identical_weights(designs) -> None:
    """Issue 10: under the anisotropic design's worst case at a = 0.25 the anisotropic loop
    has the smallest power gain (0.105 against H2 0.110 and H-inf 0.123)."""
    plant, gains = designs["identical"]
    c = compare_designs(plant, "worst-case:anisotropic", 0.25, N, seed=5, gains=gains)
    exact = {name: round(r.expected_power_gain, 3) for name, r in c.designs.items()}
    assert exact == {"h2": 0.110, "hinf": 0.123, "anisotropic": 0.105}
    assert c.best() == "anisotropic"
    aniso_hi = c.designs["anisotropic"].power_gain_ci95[1]   # and significantly so
    assert all(c.designs[name].power_gain_ci95[0] > aniso_hi for name in ("h2", "hinf"))


def test_power_gain_interval_covers_at_its_level() -> None:
    """Coverage of the batch-means interval: 200 independent short runs of a lightly damped
    loop under a coloured disturbance; at 95 % the count of misses is Binomial(200, 0.05)
    (mean 10, P(> 21) < 1e-3)."""
    one = np.ones((1, 1))
    loop = StateSpace([[0.9]], one, one, 0 * one)
    shape = anisotropic_filter(0.5, 1, rng=np.random.default_rng(0), order=1).filter
    exact = h2_norm(loop.series(shape)) / h2_norm(shape)
    misses = 0
    for seed in range(200):
        w, (z,) = _drive(shape, [loop], 4000, np.random.default_rng(seed))
        lo, hi = power_gain(w, z).ci95
        misses += not lo <= exact <= hi
    assert misses <= 21


def test_blockwise_driving_equals_the_joint_system(designs) -> None:
    """_drive simulates the filter and each loop separately; the fan-out system of all of
    them, sampled with the same generator, gives the same sequences."""
    plant, gains = designs["identical"]
    loops = [closed_loop(plant, gains[name]) for name in DESIGNS]
    shape = anisotropic_filter(0.5, 6, rng=np.random.default_rng(1)).filter
    w, outputs = _drive(shape, loops, 2000, np.random.default_rng(3))
    together = sample(_fan_out(shape, loops), 2000, np.random.default_rng(3))
    blockwise = np.hstack([w, *outputs])
    assert np.abs(together - blockwise).max() <= 1e-10 * np.abs(blockwise).max()


def test_sweep_points_lie_on_the_norm_curves_and_the_order_flips(designs) -> None:
    plant, gains = designs["identical"]
    s = sweep_worst_case(plant, [0.25, 3.0], 0.25, 40_000, seed=6, gains=gains,
                         curve_points=7)
    for (level, source), c in s.points.items():
        on_curve = s.curves[source][s.curve_levels.index(level)]
        assert c.designs[source].expected_power_gain == pytest.approx(on_curve, rel=1e-8)
        assert within(c.designs[source], on_curve, rel=0.03)
    curves = {name: np.array(values) for name, values in s.curves.items()}
    assert all(np.all(np.diff(values) >= -1e-12) for values in curves.values())
    # at a = 0 H2 has the smallest norm, at a = 3 H-infinity has a smaller one than H2
    assert curves["h2"][0] < curves["anisotropic"][0] < curves["hinf"][0]
    assert curves["hinf"][-1] < curves["h2"][-1]
    at = s.curve_levels.index(0.25)   # the anisotropic design is best at its own level
    assert curves["anisotropic"][at] < min(curves["h2"][at], curves["hinf"][at])
    assert len(s.rows()) == 2 * 3 * 3


def test_disturbance_spec_parsing_and_validation() -> None:
    assert DisturbanceSpec.parse("white", 0.3) == DisturbanceSpec("white")
    assert DisturbanceSpec.parse("anisotropic:1.5", 0.3).level == 1.5
    spec = DisturbanceSpec.parse("worst-case:hinf", 0.3)
    assert (spec.kind, spec.level, spec.design, str(spec)) == ("worst-case", 0.3, "hinf",
                                                              "worst-case:hinf")
    for text in ("pink", "anisotropic", "worst-case", "white:1"):
        with pytest.raises(ValueError, match="disturbance: must be white, anisotropic:LEVEL"):
            DisturbanceSpec.parse(text, 0.3)
    with pytest.raises(ValueError, match="disturbance: LEVEL of 'anisotropic:x'"):
        DisturbanceSpec.parse("anisotropic:x", 0.3)
    with pytest.raises(ValueError, match="design: must be one of h2, hinf, anisotropic"):
        DisturbanceSpec.parse("worst-case:lqr", 0.3)
    with pytest.raises(ValueError, match="level: white noise has mean anisotropy 0"):
        DisturbanceSpec("white", 0.5)
    with pytest.raises(ValueError, match="level: mean anisotropy must be finite and >= 0"):
        DisturbanceSpec("anisotropic", -1.0)
    with pytest.raises(ValueError, match="design: a worst-case disturbance needs a design"):
        DisturbanceSpec("worst-case", 0.25)


def test_bad_input_is_rejected(designs) -> None:
    plant, gains = designs["identical"]
    w = np.ones((100, 2))
    with pytest.raises(ValueError, match="w, z: must be"):
        power_gain(w, np.ones((99, 2)))
    with pytest.raises(ValueError, match="batches: must be an integer >= 2"):
        power_gain(w, w, batches=1)
    with pytest.raises(ValueError, match="w: the disturbance is identically zero"):
        power_gain(0 * w, w)
    with pytest.raises(ValueError, match="gains: missing the designs hinf"):
        compare_designs(plant, "white", gains={"h2": gains["h2"],
                                               "anisotropic": gains["anisotropic"]})
    loops = {"h2": closed_loop(plant, gains["h2"])}
    with pytest.raises(ValueError, match="design: 'hinf' is not among the loops h2"):
        compare_loops(loops, DisturbanceSpec("worst-case", 0.25, "hinf"), 1000)
    with pytest.raises(ValueError, match="seed: must be an integer >= 0"):
        compare_loops(loops, DisturbanceSpec("white"), 1000, seed=-1)
    with pytest.raises(ValueError, match="loops: need at least one"):
        compare_loops({}, DisturbanceSpec("white"), 1000)


@pytest.mark.slow
@pytest.mark.parametrize("source", DESIGNS)
def test_worst_case_identity_at_1e6_within_half_a_percent(designs, source: str) -> None:
    plant, gains = designs["identical"]
    c = compare_designs(plant, f"worst-case:{source}", 0.25, 1_000_000, seed=7, gains=gains)
    own = c.designs[source]
    assert within(own, own.anisotropic_norm, rel=0.005)
    assert abs(c.disturbance.estimated_mean_anisotropy - 0.25) < 0.01
