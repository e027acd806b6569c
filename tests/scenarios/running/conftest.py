"""A short scenario (2.4 s, two noise bursts) so that campaigns of many runs stay quick."""

from __future__ import annotations

from pathlib import Path

import pytest

SHORT = """name = "short"
seed = 1
[trajectory]
rest = 0.2
motion = 2.0
ramp = 0.5
[noise]
measurement_std = 5e-5
amplification = 10.0
windows = [[0.6, 0.9], [1.3, 1.6]]
"""


@pytest.fixture(scope="session")
def short_scenario(tmp_path_factory: pytest.TempPathFactory) -> Path:
    path = tmp_path_factory.mktemp("scenario") / "short.toml"
    path.write_text(SHORT)
    return path
