"""Shared fixtures: the paper scenarios' comparisons, run once per test session."""

from __future__ import annotations

import pytest

from scenarios.definition.settings import load_scenario
from scenarios.running.experiment import compare


@pytest.fixture(scope="session", autouse=True)
def _private_gain_cache(tmp_path_factory):
    """Tests synthesise into their own cache, never the user's."""
    mp = pytest.MonkeyPatch()
    mp.setenv("MOVING_SLIDE_CACHE", str(tmp_path_factory.mktemp("gain-cache")))
    yield
    mp.undo()


@pytest.fixture(scope="session")
def identical():
    scenario = load_scenario("paper-identical")
    return scenario, compare(scenario, scenario.seed, None)


@pytest.fixture(scope="session")
def best():
    scenario = load_scenario("paper-best")
    return scenario, compare(scenario, scenario.seed, None)
