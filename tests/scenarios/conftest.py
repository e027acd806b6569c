"""Shared fixtures: the paper scenarios' comparisons, run once per test session; a short
scenario (2.4 s, two noise bursts) so that campaigns of many runs stay quick (the gain cache
is the suite's private one, tests/conftest.py)."""

from __future__ import annotations

from pathlib import Path

import pytest

from scenarios.definition.settings import load_scenario
from scenarios.running.experiment import compare


@pytest.fixture(scope="session")
def identical():
    scenario = load_scenario("paper-identical")
    return scenario, compare(scenario, scenario.seed, None)


@pytest.fixture(scope="session")
def best():
    scenario = load_scenario("paper-best")
    return scenario, compare(scenario, scenario.seed, None)


SHORT = """name = "short"
seed = 1
[trajectory]
rest = 0.2
motion = 2.0
ramp = 0.5
[disturbance.measurement]
std = 5e-5
amplification = 10.0
windows = [[0.6, 0.9], [1.3, 1.6]]
"""


@pytest.fixture(scope="session")
def short_scenario(tmp_path_factory: pytest.TempPathFactory) -> Path:
    path = tmp_path_factory.mktemp("scenario") / "short.toml"
    path.write_text(SHORT)
    return path
