"""Smoke test of ``benchmarks/run.py``: a tiny budget on a short S, the shape of its JSON.

Only the shape and that every number is finite and positive: no timing is asserted.
"""

from __future__ import annotations

import json
import math
import subprocess
import sys
from pathlib import Path

from controllers.registry import CONTROLLERS
from synthesis.registry import METHODS

ROOT = Path(__file__).resolve().parents[2]

SHORT = """
description = "benchmark smoke test: a 2.4 s S"
seed = 1
[trajectory]
rest = 0.2
motion = 2.0
ramp = 0.5
[disturbance.measurement]
windows = [[0.5, 1.0]]
"""


def positive(value: object) -> bool:
    return isinstance(value, (int, float)) and math.isfinite(value) and value > 0


def test_quick_benchmark_json_has_every_number(tmp_path: Path) -> None:
    scenario = tmp_path / "short.toml"
    scenario.write_text(SHORT)
    done = subprocess.run([sys.executable, str(ROOT / "benchmarks" / "run.py"), "--quick", "--json",
                           "--scenario", str(scenario)], cwd=tmp_path, capture_output=True,
                          text=True, timeout=300)
    assert done.returncode == 0, done.stderr
    r = json.loads(done.stdout)

    assert positive(r["floor_s"])
    assert set(r["closed_loop"]) == set(CONTROLLERS)
    for row in r["closed_loop"].values():
        assert positive(row["wall_s"]) and positive(row["ratio"])
        assert positive(row["run_s"]) and positive(row["run_recorded_s"])
    assert positive(r["mpc_step_us"]["median"]) and positive(r["mpc_step_us"]["p99"])
    assert positive(r["mpc_step_no_linearise_us"]["median"])
    assert set(r["step_us"]) >= set(CONTROLLERS)
    assert positive(r["model_eval_us"])
    for key in ("synthesis", "synthesis_model"):
        assert set(r[key]) == set(METHODS)
        for row in r[key].values():
            assert positive(row["wall_s"]) and positive(row["solve_s"])
            assert isinstance(row["iterations"], int) and row["iterations"] > 0
    assert positive(r["anisotropic_norm_ms"])
    assert {int(Np) for Np in r["horizon_us"]} == {10, 20, 50, 100}
    assert all(positive(us) for us in r["horizon_us"].values())
    assert positive(r["peak_rss_mb"])
    assert set(r["rrd_bytes"]) == set(CONTROLLERS) and all(positive(b) for b in r["rrd_bytes"].values())
    assert r["machine"]["cores"] >= 1 and r["machine"]["numpy"]
    assert set(r["cli_import_s"]) == {"--help", "model", "synth", "run", "compare"}
    assert all(positive(s) for s in r["cli_import_s"].values())


def test_import_seconds_sums_the_top_level_imports() -> None:
    from benchmarks.run import import_seconds
    report = "\n".join([
        "import time: self [us] | cumulative | imported package",
        "import time:       100 |        100 |     inner",
        "import time:       200 |        300 |   middle",
        "import time:        50 |        350 | top",
        "a line of the command's own output",
        "import time:        20 |         20 | other"])
    assert import_seconds(report) == 370e-6
