"""``moving-slide campaign``: JSON summary, ``campaign summary DIR --figure``, bad input as one
line, and SIGTERM mid-campaign (exit 128 + 15, what finished kept and merged)."""

from __future__ import annotations

import json
import os
import signal
import subprocess
import sys
import time
from pathlib import Path

import pyarrow.parquet as pq
import pytest

from scenarios.cli.main import main


def write_campaign(folder: Path, scenario: Path, seeds: int = 2, qy: str = "[0.05]") -> Path:
    path = folder / "c.toml"
    path.write_text(f'description = "cli test"\nscenario = "{scenario}"\ncontrollers = ["h2"]\n'
                    f'seeds = {{ from = 1, count = {seeds} }}\n[grid]\n"controllers.h2.Qy" = {qy}\n')
    return path


def test_json_summary_then_summary_again_with_a_figure(short_scenario: Path, tmp_path: Path, capsys) -> None:
    pytest.importorskip("matplotlib")
    campaign = write_campaign(tmp_path, short_scenario, qy="[0.05, 0.1]")
    out = tmp_path / "out"
    assert main(["campaign", str(campaign), "--out", str(out), "--workers", "1", "--json"]) == 0
    captured = capsys.readouterr()
    summary = json.loads(captured.out, parse_constant=lambda c: pytest.fail(f"non-strict JSON {c}"))
    assert summary["runs"] == 4 and summary["cells"][1]["controllers"]["h2"]["n_completed"] == 2
    assert "4 runs (2 cells x 1 controllers x 2 seeds)" in captured.err  # count and estimate up front
    figure = tmp_path / "fig.png"
    assert main(["campaign", "summary", str(out), "--figure", str(figure)]) == 0
    text = capsys.readouterr().out
    assert "cell 1: controllers.h2.Qy=0.1" in text and "h2" in text
    assert figure.stat().st_size > 20_000  # three metric panels against Qy, and the claims panel


@pytest.mark.parametrize("argv, message", [
    (["campaign", "nope", "--out", "x"], "unknown campaign 'nope'"),
    (["campaign", "paper-claims"], "--out DIR is required"),
    (["campaign", "summary"], "give the campaign folder"),
    (["campaign", "paper-claims", "--out", "x", "--workers", "0"], "--workers: must be an integer in [1, 1024]"),
    (["campaign", "paper-claims", "--out", "x", "--workers", "2", "--scheduler", "tcp://h:1"],
     "not allowed with argument"),
])
def test_bad_input_is_one_line(argv: list[str], message: str, capsys) -> None:
    try:
        code = main(argv)
    except SystemExit as stop:  # argparse's own refusals
        code = stop.code
    err = capsys.readouterr().err.strip()
    assert code == 2 and message in err and "\n" not in err


def test_summary_of_a_folder_without_a_campaign(tmp_path: Path, capsys) -> None:
    assert main(["campaign", "summary", str(tmp_path)]) == 2
    assert "holds no campaign" in capsys.readouterr().err


def test_sigterm_stops_cleanly_and_keeps_what_finished(short_scenario: Path, tmp_path: Path) -> None:
    campaign = write_campaign(tmp_path, short_scenario, seeds=40)
    out = tmp_path / "out"
    process = subprocess.Popen([sys.executable, "-m", "scenarios", "campaign", str(campaign), "--out",
                                str(out), "--workers", "1"], stdout=subprocess.PIPE,
                               stderr=subprocess.PIPE, text=True,
                               env={**os.environ, "OPENBLAS_NUM_THREADS": "1"})
    deadline = time.monotonic() + 120
    while time.monotonic() < deadline and len(list((out / "parts").glob("*.parquet"))) < 2:
        time.sleep(0.2)
    process.send_signal(signal.SIGTERM)
    _, err = process.communicate(timeout=120)
    assert process.returncode == 128 + signal.SIGTERM, err
    assert "interrupted; every finished run is kept" in err
    rows = pq.read_table(out / "runs.parquet").num_rows
    assert 2 <= rows < 40 and json.loads((out / "summary.json").read_text())["runs"] == rows
