"""``moving-slide model``: the table, the JSON and the MJCF file."""

import json

import mujoco
import numpy as np

from scenarios.cli.main import main


def test_json_has_the_averaged_model_and_the_paper_side_by_side(capsys):
    assert main(["model", "--json"]) == 0
    report = json.loads(capsys.readouterr().out)
    assert report["Ts"] == 0.01
    a, b = np.array(report["A"]), np.array(report["B"])
    assert a.shape == (6, 6) and b.shape == (6, 4)
    assert np.array(report["paper_B"])[4, 1] == -0.010626                # ERRATA 1
    assert np.abs(report["B_velocity_rows_relative_error"]).max() <= 0.05
    assert report["samples"] == 901


def test_table_names_both_models_and_the_error(capsys):
    assert main(["model"]) == 0
    out = capsys.readouterr().out
    assert "A (ours)" in out and "A (paper)" in out and "B (paper)" in out
    assert "max |error| = 2.82 %" in out


def test_mjcf_file_loads_in_mujoco(tmp_path, capsys):
    path = tmp_path / "slide.xml"
    assert main(["model", "--mjcf", str(path)]) == 0
    model = mujoco.MjModel.from_xml_path(str(path))
    assert (model.nq, model.nu, model.neq) == (11, 4, 4)
    assert capsys.readouterr().out == ""


def test_unwritable_mjcf_path_is_one_error_line(tmp_path, capsys):
    assert main(["model", "--mjcf", str(tmp_path / "missing" / "slide.xml")]) == 2
    err = capsys.readouterr().err.strip().splitlines()
    assert len(err) == 1 and err[0].startswith("moving-slide: error: --mjcf: cannot write")
