"""Fixtures of the whole suite: every test synthesises into a private gain cache, never the
user's (the one place this is set; tests that need an empty or no cache set their own)."""

from __future__ import annotations

import pytest


@pytest.fixture(scope="session", autouse=True)
def _private_gain_cache(tmp_path_factory: pytest.TempPathFactory):
    mp = pytest.MonkeyPatch()
    mp.setenv("MOVING_SLIDE_CACHE", str(tmp_path_factory.mktemp("gain-cache")))
    yield
    mp.undo()
