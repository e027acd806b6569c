"""Shared fixtures: the paper scenarios' comparisons, run once per test session (the gain
cache is the suite's private one, tests/conftest.py)."""

from __future__ import annotations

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
