"""Imports flow one way (docs/ARCHITECTURE.md): every import statement of every module,
lazy ones inside functions included, is read with ``ast`` and checked against the layers.

Top-level packages: ``moving_slide`` (errors and range checks every package shares) imports
none of the others; ``synthesis`` (matrices only) and ``robot`` know none of the others;
``controllers`` may use both but no scenario; ``scenarios`` uses everything. Inside
``scenarios`` the layers, bottom to top, are definition -> simulation -> evaluation -> output
-> running -> cli: a module imports only from its own layer or those below.
"""

from __future__ import annotations

import ast
from pathlib import Path

import pytest

ROOT = Path(__file__).resolve().parents[1]
PACKAGES = ("moving_slide", "robot", "synthesis", "controllers", "scenarios")
FORBIDDEN = {                      # top-level package -> project packages it must not import
    "moving_slide": {"robot", "synthesis", "controllers", "scenarios"},
    "synthesis": {"robot", "controllers", "scenarios"},
    "robot": {"controllers", "scenarios", "synthesis"},
    "controllers": {"scenarios"},
    "scenarios": set(),
}
SCENARIO_LAYERS = ("definition", "simulation", "evaluation", "output", "running", "cli")
# modules of scenarios/ outside the subpackages: the package docstring (bottom) and
# ``python -m scenarios`` (the command line, top)
SCENARIO_MODULES = {"__init__": "definition", "__main__": "cli"}


def module_name(path: Path) -> str:
    parts = list(path.relative_to(ROOT).with_suffix("").parts)
    if parts[-1] == "__init__":
        parts.pop()
    return ".".join(parts)


def imported_modules(source: str, name: str, is_package: bool) -> list[tuple[int, str]]:
    """(line, absolute module name) of every import in ``source`` (module ``name``), relative
    imports resolved, ``from X import Y`` counted as X.Y (Y may be a submodule)."""
    found = []
    package = name if is_package else name.rpartition(".")[0]
    for node in ast.walk(ast.parse(source)):
        if isinstance(node, ast.Import):
            found += [(node.lineno, alias.name) for alias in node.names]
        elif isinstance(node, ast.ImportFrom):
            base = node.module or ""
            if node.level:
                anchor = package.split(".")[:len(package.split(".")) - (node.level - 1)]
                base = ".".join(anchor + ([base] if base else []))
            found += [(node.lineno, f"{base}.{alias.name}" if base else alias.name)
                      for alias in node.names]
    return found


def layer(module: str) -> str | None:
    """The scenarios layer of a module name, or None outside scenarios."""
    parts = module.split(".")
    if parts[0] != "scenarios":
        return None
    if len(parts) == 1:
        return SCENARIO_LAYERS[0]
    return parts[1] if parts[1] in SCENARIO_LAYERS else SCENARIO_MODULES.get(parts[1])


def violations(source: str, name: str, is_package: bool = False) -> list[str]:
    """Each import of module ``name`` that runs against the layering, as 'line: why'."""
    top = name.split(".")[0]
    own_layer = layer(name)
    wrong = []
    for line, target in imported_modules(source, name, is_package):
        target_top = target.split(".")[0]
        if target_top in FORBIDDEN.get(top, set()):
            wrong.append(f"{line}: {name} imports {target} ({top} must not import {target_top})")
        elif own_layer is not None and target_top == "scenarios":
            target_layer = layer(target)
            if target_layer is None:
                wrong.append(f"{line}: {name} imports {target}, which is in no scenarios layer")
            elif SCENARIO_LAYERS.index(target_layer) > SCENARIO_LAYERS.index(own_layer):
                wrong.append(f"{line}: {name} ({own_layer}) imports {target} ({target_layer}, "
                             f"a higher layer)")
    return wrong


def project_modules() -> list[Path]:
    return sorted(path for package in PACKAGES for path in (ROOT / package).rglob("*.py"))


def test_every_scenarios_module_lies_in_a_layer():
    outside = [module_name(p) for p in (ROOT / "scenarios").rglob("*.py")
               if layer(module_name(p)) is None]
    assert not outside, f"modules of scenarios/ in no layer: {outside}"


@pytest.mark.parametrize("path", project_modules(), ids=lambda p: str(p.relative_to(ROOT)))
def test_imports_follow_the_layers(path: Path):
    name = module_name(path)
    assert not violations(path.read_text(encoding="utf-8"), name, path.name == "__init__.py")


def test_the_check_finds_what_it_must():
    """The checker itself: each kind of violation is caught, allowed imports pass."""
    assert violations("from robot import MovingSlide", "synthesis.plant")
    assert violations("import controllers.mpc", "robot.slide")
    assert violations("from robot.kinematics import Kinematics", "moving_slide.checks")
    assert violations("def f():\n    from scenarios.definition import settings\n", "controllers.mpc")
    assert violations("from scenarios.running.experiment import run_one",
                      "scenarios.output.report")
    assert violations("from ..cli import main", "scenarios.running.experiment")
    assert violations("from scenarios.cli.main import main", "scenarios")
    assert not violations("from scenarios.definition.settings import Scenario",
                          "scenarios.simulation.build")
    assert not violations("from ..definition.settings import Scenario", "scenarios.output.report")
    assert not violations("from . import commands", "scenarios.cli", is_package=True)
    assert not violations("from robot import MovingSlide\nimport numpy", "controllers.mpc")
    assert not violations("from scenarios.cli.main import main", "scenarios.__main__")
