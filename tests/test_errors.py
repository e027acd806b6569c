"""The exception hierarchy and its exit codes: bad input 2, a state no model can take 3 (a
diverged run exits 3 too), a failed synthesis 4; a bug stays a traceback, inside a run too,
and library messages never name the CLI's flags."""

from __future__ import annotations

import ast
import re
from pathlib import Path

import numpy as np
import pytest

import scenarios.cli.commands.model as model_command
from moving_slide.errors import (
    EXIT_BAD_INPUT,
    EXIT_DIVERGED,
    EXIT_SYNTHESIS_FAILED,
    BadInput,
    MovingSlideError,
    SingularMatrixError,
    StateError,
    SynthesisError,
)
from robot import MovingSlide
from scenarios.cli.main import main
from scenarios.definition.reference import scenario_reference
from scenarios.definition.settings import load_scenario
from scenarios.simulation.loop import simulate

ROOT = Path(__file__).resolve().parents[1]


def test_the_hierarchy():
    assert issubclass(BadInput, ValueError) and issubclass(StateError, BadInput)
    assert issubclass(SingularMatrixError, np.linalg.LinAlgError)
    assert issubclass(SynthesisError, MovingSlideError) and not issubclass(SynthesisError, ValueError)
    codes = [BadInput.exit_code, StateError.exit_code, SynthesisError.exit_code]
    assert codes == [EXIT_BAD_INPUT, EXIT_DIVERGED, EXIT_SYNTHESIS_FAILED] == [2, 3, 4]


def test_the_model_raises_state_errors_for_states_it_cannot_take():
    slide = MovingSlide()
    with pytest.raises(StateError, match="out of reach"):
        slide.discrete_model(np.array([1.0, 0.0, 0.0]), np.zeros(3), 0.01)
    with pytest.raises(StateError, match="NaN"):
        slide.discrete_model(np.array([np.nan, 0.0, 0.0]), np.zeros(3), 0.01)
    with pytest.raises(BadInput, match="shape") as wrong_shape:
        slide.discrete_model(np.zeros(2), np.zeros(3), 0.01)
    assert not isinstance(wrong_shape.value, StateError)


@pytest.mark.parametrize("error, code", [
    (BadInput("x: must be > 0, got -1"), 2), (StateError("pose out of reach"), 3),
    (SynthesisError("h2: infeasible"), 4)])
def test_each_error_is_one_line_with_its_exit_code(error, code, monkeypatch, capsys):
    def fail(args):
        raise error
    monkeypatch.setattr(model_command, "run", fail)
    assert main(["model"]) == code
    assert capsys.readouterr().err.strip().splitlines() == [f"moving-slide: error: {error}"]


def test_a_bug_stays_a_traceback(monkeypatch):
    def bug(args):
        raise ValueError("operands could not be broadcast together")   # numpy's, not ours
    monkeypatch.setattr(model_command, "run", bug)
    with pytest.raises(ValueError, match="broadcast"):
        main(["model"])


class Broken:
    """A controller with a bug: a plain error from its own code at step 5."""

    name, horizon = "broken", 0

    def __init__(self, error: Exception) -> None:
        self.error, self.k = error, 0

    def reset(self) -> None:
        self.k = 0

    def diagnostics(self) -> dict[str, float]:
        return {}

    def step(self, x, r):
        self.k += 1
        if self.k == 5:
            raise self.error
        return np.zeros(4)


@pytest.fixture(scope="module")
def short_run():
    scenario = load_scenario("paper-identical")
    return scenario, MovingSlide(scenario.robot), scenario_reference(scenario)


@pytest.mark.parametrize("error", [ValueError("shapes (4,6) and (5,) not aligned"),
                                   np.linalg.LinAlgError("Singular matrix"), TypeError("bug")])
def test_a_bug_in_a_controller_is_never_a_divergence(error, short_run):
    scenario, slide, reference = short_run
    with pytest.raises(type(error)):
        simulate(scenario, Broken(error), 0, slide, reference)


def test_a_state_error_in_a_controller_ends_the_run_as_diverged(short_run):
    scenario, slide, reference = short_run
    log = simulate(scenario, Broken(StateError("x = [nan ...] contains NaN or inf")), 0, slide,
                   reference)
    assert log.status == "diverged at t = 0.04 s: x = [nan ...] contains NaN or inf"
    assert log.steps == 4


FLAG = re.compile(r"(?<![\w-])--[a-z][a-z-]*")


def _messages(path: Path) -> list[tuple[int, str]]:
    """String constants (f-string parts included) inside the raise statements of a module."""
    found = []
    for node in ast.walk(ast.parse(path.read_text(encoding="utf-8"))):
        if isinstance(node, ast.Raise) and node.exc is not None:
            found += [(node.lineno, c.value) for c in ast.walk(node.exc)
                      if isinstance(c, ast.Constant) and isinstance(c.value, str)]
    return found


def test_library_errors_never_name_cli_flags():
    library = [p for package in ("moving_slide", "robot", "controllers", "synthesis", "scenarios")
               for p in (ROOT / package).rglob("*.py") if "cli" not in p.relative_to(ROOT).parts]
    flagged = [f"{p.relative_to(ROOT)}:{line}: {text!r}" for p in library
               for line, text in _messages(p) if FLAG.search(text)]
    assert not flagged, flagged
    assert FLAG.search("--out {path}: folder") and not FLAG.search("a-b --- c")
