"""Disturbance streams: drawn up front, each from its own child of the run's seed; amplified
in their windows (also at every traversal); per-channel levels; kinds by name."""

from __future__ import annotations

import numpy as np
import pytest

from scenarios.definition.disturbances import KINDS, Disturbances, draw_disturbances
from scenarios.definition.disturbances.white import WhiteStream
from scenarios.definition.settings import scenario_from_dict

T = np.arange(901) * 0.01
PERIOD = 9.01


def _paper(**streams) -> Disturbances:
    return Disturbances(**streams)


def test_streams_are_seeded_independently_and_amplified_in_windows():
    settings = _paper(wrench=WhiteStream(std=0.01, windows=((2.2, 3.2),)))
    a, b, c = (draw_disturbances(settings, T, s, PERIOD).samples for s in (7, 7, 8))
    assert all(np.array_equal(a[k], b[k]) for k in a) and not np.allclose(a["measurement"], c["measurement"])
    # each stream has its own child of SeedSequence(7): switching the wrench off leaves the
    # measurement noise as it was, and it equals the first child's standard normals
    alone = draw_disturbances(_paper(), T, 7, PERIOD).samples
    assert np.array_equal(alone["measurement"], a["measurement"]) and not alone["wrench"].any()
    child = np.random.SeedSequence(7).spawn(4)[0]   # measurement: child 0 (1 is the robot's)
    level = draw_disturbances(settings, T, 7, PERIOD).level["measurement"]
    expected = np.random.default_rng(child).standard_normal((T.size, 6)) * 5e-5 * level[:, None]
    assert np.array_equal(a["measurement"], expected)
    inside = ((T >= 2.2 - 1e-9) & (T < 3.2 - 1e-9)) | ((T >= 4.2 - 1e-9) & (T < 5.2 - 1e-9)) \
        | ((T >= 6.2 - 1e-9) & (T < 7.2 - 1e-9))
    assert inside.sum() == 300 and np.array_equal(level, np.where(inside, 10.0, 1.0))
    ratio = a["measurement"][inside].std() / a["measurement"][~inside].std()
    assert 9.0 < ratio < 11.0


def test_per_channel_levels_and_zero_is_exactly_zero():
    std = (1e-5, 2e-5, 3e-4, 1e-3, 2e-3, 3e-2)
    drawn = draw_disturbances(_paper(measurement=WhiteStream(std=std, amplification=1.0)),
                              np.arange(40000) * 0.01, 3, 400.01).samples
    assert np.allclose(drawn["measurement"].std(axis=0) / np.array(std), 1.0, atol=0.02)
    assert not drawn["process"].any() and not drawn["wrench"].any()
    with pytest.raises(ValueError, match=r"std: must be one number or 6 \(one per channel\), got 2"):
        _paper(measurement=WhiteStream(std=(1e-5, 1e-5)))
    with pytest.raises(ValueError, match=r"std\[1\]: must be a finite number >= 0, got -1"):
        WhiteStream(std=(1.0, -1.0))


def test_windows_repeat_at_every_traversal():
    stream = WhiteStream(std=1.0, windows=((1.0, 2.0),), every_traversal=True)
    assert stream.bursts(27.0, 9.0) == ((1.0, 2.0), (10.0, 11.0), (19.0, 20.0))
    t = np.arange(2700) * 0.01
    level = stream.level(t, 9.0)
    assert np.array_equal(level == 10.0, ((t % 9.0) >= 1.0 - 1e-9) & ((t % 9.0) < 2.0 - 1e-9))


def test_kinds_from_toml_and_bad_kinds_named():
    s = scenario_from_dict({"name": "x", "disturbance": {
        "measurement": {"std": 0.0}, "process": {"kind": "worst-case", "design": "h2", "a": 0.5, "std": 1e-5},
        "wrench": {"kind": "anisotropic", "mean_anisotropy": 0.3, "std": 0.01}},
        "controllers": {"mpc-tuned": {"nominal_error_std": 1e-4}}}, "x.toml")
    assert type(s.disturbance.process) is KINDS["worst-case"] and s.disturbance.process.design == "h2"
    assert s.disturbance.wrench.mean_anisotropy == 0.3
    for table, message in (
            ({"process": {"kind": "pink"}}, r"disturbance.process.kind: unknown kind 'pink'; allowed: white, anisotropic, worst-case"),
            ({"process": {"kind": "worst-case", "design": "lqr"}}, r"design: must be one of h2, hinf, anisotropic"),
            ({"process": {"kind": "anisotropic", "std": [1.0] * 6}}, r"takes one std for all channels"),
            ({"measurement": {"kind": "worst-case"}}, r"belongs to the process stream only"),
            ({"process": {"mean_anisotropy": 0.2}}, r"disturbance.process.mean_anisotropy: unknown key"),
            ({"wrench": {"windows": [[8.0, 12.0]]}}, r"disturbance.wrench.windows\[0\].*ends after the run")):
        with pytest.raises(ValueError, match=message):
            scenario_from_dict({"name": "x", "disturbance": table}, "x.toml")
    with pytest.raises(ValueError, match=r"even number of physics steps per Ts, got 5"):
        scenario_from_dict({"name": "x", "timing": {"physics_step": 0.002},
                            "disturbance": {"process": {"std": 1e-5}}}, "x.toml")
