"""``moving-slide attenuation``: the three identities of THEORY through the command's JSON,
on the paper plant at N = 2e5 (the designs come through the test's own gain cache)."""

from __future__ import annotations

import json
import math

import pytest

from scenarios.cli.main import main

N = "200000"
FIELDS = {"power_gain", "power_gain_ci95", "h2_norm", "hinf_norm", "anisotropic_norm"}


def _attenuation(capsys, *argv: str) -> dict:
    assert main(["attenuation", "--plant", "paper", "--qy", "0.05", "--qu", "1e-4", "--a", "0.25",
                 "--steps", N, "--seed", "3", "--json", *argv]) == 0
    return json.loads(capsys.readouterr().out)


def test_white_noise_power_gain_is_h2_norm_over_sqrt_mw(capsys):
    data = _attenuation(capsys, "--disturbance", "white")
    assert set(data) == {"disturbance", "designs"}
    assert set(data["disturbance"]) == {"kind", "mean_anisotropy", "estimated_mean_anisotropy"}
    assert data["disturbance"]["kind"] == "white" and data["disturbance"]["mean_anisotropy"] == 0.0
    assert abs(data["disturbance"]["estimated_mean_anisotropy"]) < 0.02
    for name, d in data["designs"].items():
        assert set(d) == FIELDS
        assert d["power_gain"] == pytest.approx(d["h2_norm"] / math.sqrt(6), rel=0.01), name
        assert d["power_gain_ci95"][0] < d["power_gain"] < d["power_gain_ci95"][1]


@pytest.mark.parametrize("design", ["anisotropic", "h2"])
def test_worst_case_power_gain_is_the_anisotropic_norm_and_bounds_every_loop(capsys, design):
    data = _attenuation(capsys, "--disturbance", f"worst-case:{design}")
    disturbance = data["disturbance"]
    assert disturbance["kind"] == "worst-case" and disturbance["mean_anisotropy"] == pytest.approx(0.25, abs=1e-9)
    assert abs(disturbance["estimated_mean_anisotropy"] - 0.25) < 0.02
    own = data["designs"][design]
    assert own["power_gain"] == pytest.approx(own["anisotropic_norm"], rel=0.01)
    for name, d in data["designs"].items():  # no loop beats its own norm at that level
        assert d["power_gain_ci95"][0] <= d["anisotropic_norm"], name
    if design == "anisotropic":  # the numbers: 0.105 against H2 0.110 and H-inf 0.123
        gains = {n: d["power_gain"] for n, d in data["designs"].items()}
        assert min(gains, key=gains.get) == "anisotropic"


def test_coloured_noise_of_a_level_stays_below_every_norm(capsys):
    data = _attenuation(capsys, "--disturbance", "anisotropic:0.5")
    assert abs(data["disturbance"]["estimated_mean_anisotropy"] - 0.5) < 0.02
    for name, d in data["designs"].items():
        assert d["power_gain_ci95"][0] <= d["anisotropic_norm"], name


def test_sweep_json_and_figure(tmp_path, capsys):
    figure = tmp_path / "attenuation.png"
    assert main(["attenuation", "--sweep-a", "0,1", "--steps", "20000", "--json",
                 "--figure", str(figure)]) == 0
    data = json.loads(capsys.readouterr().out)
    own = [r for r in data["rows"] if r["design"] == r["worst_case_of"]]
    assert len(own) == 6 and figure.stat().st_size > 10_000
    assert all(r["power_gain_ci95"][0] <= r["anisotropic_norm"] * 1.05 for r in data["rows"])


@pytest.mark.parametrize(("argv", "message"), [
    (["--disturbance", "pink"], "disturbance: must be white, anisotropic:LEVEL or worst-case:DESIGN"),
    (["--disturbance", "worst-case:lqr"], "design: must be one of h2, hinf, anisotropic"),
    (["--steps", "10"], "--steps: must be an integer >= 1000"),
    (["--figure", "x.png"], "--figure: needs --sweep-a"),
])
def test_bad_options_are_one_line(argv, message, capsys):
    assert main(["attenuation", *argv]) == 2
    err = capsys.readouterr().err.strip()
    assert message in err and len(err.splitlines()) == 1
