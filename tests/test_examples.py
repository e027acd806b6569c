"""Every Examples section of the project's docstrings runs and shows what it claims
(doctest on each module that has one)."""

from __future__ import annotations

import doctest
import importlib
from pathlib import Path

import pytest

ROOT = Path(__file__).resolve().parents[1]
PACKAGES = ("moving_slide", "robot", "controllers", "synthesis", "scenarios")


def modules_with_examples() -> list[str]:
    names = []
    for package in PACKAGES:
        for path in sorted((ROOT / package).rglob("*.py")):
            if ">>> " in path.read_text(encoding="utf-8"):
                parts = path.relative_to(ROOT).with_suffix("").parts
                names.append(".".join(parts[:-1] if parts[-1] == "__init__" else parts))
    return names


MAIN_ENTRY_POINTS = {  # module: names whose docstring must show an example
    "scenarios.definition.settings": ["load_scenario"],
    "scenarios.running.experiment": ["run_one", "compare"],
    "synthesis.statefbk": ["design"],
    "robot.slide": ["MovingSlide"],
    "robot.plant": ["MujocoPlant"],
    "controllers.mpc": ["MPC"],
    "controllers.static_feedback": ["StaticFeedback"],
}


@pytest.mark.parametrize("module, names", MAIN_ENTRY_POINTS.items())
def test_main_entry_points_have_examples(module, names):
    for name in names:
        doc = getattr(importlib.import_module(module), name).__doc__ or ""
        assert "Examples\n" in doc and ">>> " in doc, f"{module}.{name}"


@pytest.mark.parametrize("module", modules_with_examples())
def test_examples_run(module):
    result = doctest.testmod(importlib.import_module(module), optionflags=doctest.ELLIPSIS)
    assert result.attempted > 0 and result.failed == 0
