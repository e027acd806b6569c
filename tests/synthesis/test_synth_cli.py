"""``moving-slide synth``: JSON and readable output, sweep, bad input as a one-line error."""

from __future__ import annotations

import argparse
import json

import numpy as np
import pytest

from scenarios.cli.commands import synth as command
from synthesis.plant import paper_plant
from synthesis.statefbk import closed_loop
from synthesis.sysnorm import anisotropic_norm


def run(argv: list[str], capsys: pytest.CaptureFixture[str]) -> tuple[int, str]:
    parser = argparse.ArgumentParser(prog="moving-slide")
    command.register(parser.add_subparsers(dest="command"))
    args = parser.parse_args(argv)
    code = args.handler(args)
    return code, capsys.readouterr().out


def test_json_design(capsys: pytest.CaptureFixture[str]) -> None:
    code, out = run(["synth", "--method", "anisotropic", "--a", "0.25", "--qy", "0.05",
                     "--qu", "1e-4", "--plant", "paper", "--json"], capsys)
    assert code == 0
    data = json.loads(out)
    assert set(data) == {"method", "a", "gamma", "status", "iterations", "solve_s", "Kx", "Kr",
                         "norms"}
    assert data["method"] == "anisotropic" and data["a"] == 0.25 and data["status"] == "optimal"
    Kx, Kr = np.array(data["Kx"]), np.array(data["Kr"])
    assert Kx.shape == (4, 6) and Kr.shape == (4, 3)
    np.testing.assert_allclose(Kr, -Kx[:, :3], atol=1e-9)
    norm = anisotropic_norm(closed_loop(paper_plant(), Kx), 0.25).value
    assert data["gamma"] == pytest.approx(norm, rel=1e-5)
    assert data["norms"]["anisotropic"] == pytest.approx(norm, rel=1e-9)


def test_readable_summary_and_weights(capsys: pytest.CaptureFixture[str]) -> None:
    code, out = run(["synth", "--method", "hinf", "--qy", "0.7", "--qu", "5e-5"], capsys)
    assert code == 0
    assert "method hinf" in out and "Kx =" in out and "Kr =" in out
    gamma = float(out.split("gamma = ")[1].split()[0])
    assert gamma == pytest.approx(0.8984857, rel=1e-5)


def test_sweep_json_and_table(capsys: pytest.CaptureFixture[str]) -> None:
    code, out = run(["synth", "--sweep-a", "1,0,0.25", "--json"], capsys)
    assert code == 0
    rows = json.loads(out)
    assert [row["a"] for row in rows] == [0.0, 0.25, 1.0]
    gammas = [row["gamma"] for row in rows]
    assert gammas == sorted(gammas)
    assert rows[0]["kx_distance_h2"] < 1e-6
    code, out = run(["synth", "--sweep-a", "0,1"], capsys)
    assert code == 0 and "gamma/hinf" in out and len(out.strip().splitlines()) == 4


@pytest.mark.parametrize(("argv", "message"), [
    (["synth", "--a", "-1"], "a: mean anisotropy level must be finite and >= 0"),
    (["synth", "--a", "nan"], "a: mean anisotropy level must be finite and >= 0"),
    (["synth", "--qy", "0"], "Qy = 0.0: must be a finite scalar > 0"),
    (["synth", "--qu=-1e-4"], "Qu = -0.0001: must be a finite scalar > 0"),
    (["synth", "--sweep-a", ","], "levels: need at least one"),
])
def test_bad_input_is_a_value_error(argv: list[str], message: str,
                                    capsys: pytest.CaptureFixture[str]) -> None:
    with pytest.raises(ValueError, match=message):
        run(argv, capsys)


def test_registered_in_the_cli(capsys: pytest.CaptureFixture[str]) -> None:
    """Through ``moving-slide`` itself, once every registered command module is importable."""
    from scenarios.cli import main as cli

    assert cli.main(["synth", "--method", "h2", "--json"]) == 0
    assert json.loads(capsys.readouterr().out)["method"] == "h2"
    assert cli.main(["synth", "--a", "-1"]) == 2
    assert capsys.readouterr().err.strip() == (
        "moving-slide: error: a: mean anisotropy level must be finite and >= 0, got -1.0")
