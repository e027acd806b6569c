"""Synthesis never hands out a silent gain: an infeasible or inaccurate solve, a solver crash
or a gain that fails the independent norm check is a SynthesisError saying which and why; a
design depends on nothing but its inputs. The disk cache of gains is invalidated by any change
of plant, weights, level or method, and a corrupted cache file is synthesised again."""

from __future__ import annotations

import dataclasses
import json
from collections.abc import Callable
from pathlib import Path

import cvxpy as cp
import numpy as np
import pytest

import scenarios.simulation.gains
import synthesis.statefbk as statefbk
from moving_slide.errors import EXIT_SYNTHESIS_FAILED
from scenarios.cli.main import main
from synthesis.plant import GeneralisedPlant, paper_plant
from synthesis.statefbk import SynthesisError, SynthesisResult, design

PLANT = paper_plant()


def force_status(monkeypatch: pytest.MonkeyPatch, statuses: list[str | None]) -> list[str | None]:
    """Each solve gets the next status of ``statuses`` (the last repeats; None: the real one);
    returns the list of statuses handed out."""
    real, handed = cp.Problem.solve, []

    def solve(self: cp.Problem, *args, **kwargs):
        value = real(self, *args, **kwargs)
        forced = statuses[min(len(handed), len(statuses) - 1)]
        handed.append(forced)
        if forced is not None:
            self._status = forced
        return value
    monkeypatch.setattr(cp.Problem, "solve", solve)
    return handed


STATUS_CASES = [
    ("infeasible", "h2", ["infeasible"], 1,
     r"^h2: infeasible \(status infeasible\) for this plant, weights and a = 0.25$"),
    ("infeasible-inaccurate", "hinf", ["infeasible_inaccurate"], 1,
     r"^hinf: infeasible \(status infeasible_inaccurate\)"),
    ("unbounded", "anisotropic", ["unbounded"], 1, r"^anisotropic: infeasible \(status unbounded\)"),
    ("inaccurate-on-every-pass", "anisotropic", ["optimal_inaccurate"], 3,
     r"^anisotropic: no verified gain for a = 0.25: problem not solved to optimality "
     r"\(status optimal_inaccurate\) \(large a approaches hinf_design"),
    ("iteration-limit", "hinf", ["user_limit"], 3,
     r"^hinf: no verified gain for a = 0.25: problem not solved to optimality \(status user_limit\)$"),
]


@pytest.mark.parametrize(("method", "statuses", "solves", "message"), [c[1:] for c in STATUS_CASES],
                         ids=[c[0] for c in STATUS_CASES])
def test_a_bad_solver_status_is_an_error_saying_which(method: str, statuses: list[str | None], solves: int,
                                                      message: str, monkeypatch: pytest.MonkeyPatch) -> None:
    handed = force_status(monkeypatch, statuses)
    with pytest.raises(SynthesisError, match=message):
        design(PLANT, method, 0.25)
    assert len(handed) == solves  # inaccurate: retried with each tighter setting, then refused


def test_an_inaccurate_first_pass_is_retried_and_then_verified(monkeypatch: pytest.MonkeyPatch) -> None:
    reference = design(PLANT, "hinf", 0.25)
    handed = force_status(monkeypatch, ["optimal_inaccurate", None])
    retried = design(PLANT, "hinf", 0.25)
    assert handed == ["optimal_inaccurate", None] and retried.status == "optimal"
    assert retried.gamma == pytest.approx(reference.gamma, rel=1e-6)
    assert abs(retried.norms["hinf"] - retried.gamma) <= 1e-4 * retried.gamma


def _scaled_norms(factor: float) -> Callable:
    real = statefbk._closed_loop_norms
    return lambda plant, Kx, a: {key: factor * value for key, value in real(plant, Kx, a).items()}


def _unusable(plant: GeneralisedPlant, Kx: np.ndarray, a: float) -> dict[str, float]:
    raise ValueError("closed loop is unstable")


def _solver_crash(self: cp.Problem, *args, **kwargs) -> float:
    raise cp.error.SolverError("Clarabel failed with an internal error")


CHECK_CASES = [
    ("norm-disagrees", statefbk, "_closed_loop_norms", _scaled_norms(1.01), "hinf",
     r"^hinf: no verified gain for a = 0.25: gamma \S+ disagrees with the closed loop's hinf norm "
     r"\S+ \(relative 9.90e-03 > 1e-04\); gamma \S+ disagrees"),
    ("norm-slightly-off", statefbk, "_closed_loop_norms", _scaled_norms(1 + 2e-5), "anisotropic",
     r"disagrees with the closed loop's anisotropic norm \S+ \(relative 2.00e-05 > 1e-05\)"),
    ("closed-loop-unusable", statefbk, "_closed_loop_norms", _unusable, "h2",
     r"^h2: no verified gain for a = 0.25: closed loop of the returned gain is not usable "
     r"\(closed loop is unstable\)"),
    ("solver-crash", cp.Problem, "solve", _solver_crash, "h2",
     r"^h2: solver failed \(Clarabel failed with an internal error\)$"),
]


@pytest.mark.parametrize(("owner", "name", "replacement", "method", "message"),
                         [c[1:] for c in CHECK_CASES], ids=[c[0] for c in CHECK_CASES])
def test_a_gain_failing_its_check_is_never_returned(owner: object, name: str, replacement: Callable,
                                                    method: str, message: str,
                                                    monkeypatch: pytest.MonkeyPatch) -> None:
    monkeypatch.setattr(owner, name, replacement)
    with pytest.raises(SynthesisError, match=message):
        design(PLANT, method, 0.25)


def test_a_design_does_not_depend_on_what_was_solved_before(monkeypatch: pytest.MonkeyPatch) -> None:
    """Regression: cvxpy's warm start reused the last Clarabel solver with its settings, so a
    design after a retried one (tight settings) or after a first one came out different."""
    first = design(PLANT, "h2", 0.25)
    with monkeypatch.context() as mp:
        force_status(mp, ["optimal_inaccurate", None])
        design(paper_plant(qy=0.7, qu=5e-5), "h2", 0.25)   # solved at tighter settings
    for _ in range(2):
        again = design(PLANT, "h2", 0.25)
        np.testing.assert_array_equal(again.Kx, first.Kx)
        assert again.gamma == first.gamma


def test_the_cli_reports_a_failed_synthesis_and_caches_nothing(
        tmp_path: Path, monkeypatch: pytest.MonkeyPatch, capsys: pytest.CaptureFixture[str]) -> None:
    monkeypatch.setenv("MOVING_SLIDE_CACHE", str(tmp_path / "cache"))
    force_status(monkeypatch, ["infeasible"])
    out = tmp_path / "h2.rrd"
    # a synthesis failure is not bad input: its own exit code (moving_slide.errors)
    assert main(["run", "paper-identical", "--controller", "h2", "--out", str(out)]) == EXIT_SYNTHESIS_FAILED == 4
    assert capsys.readouterr().err.strip().splitlines() == [
        "moving-slide: error: h2: infeasible (status infeasible) for this plant, weights and a = 0.25"]
    assert not out.exists() and not list(tmp_path.rglob("*.json"))


# --- the disk cache ------------------------------------------------------------------------

@pytest.fixture
def cache(tmp_path: Path, monkeypatch: pytest.MonkeyPatch) -> tuple[Path, list[tuple]]:
    """An empty cache folder, and the list of (method, a) that were really synthesised."""
    monkeypatch.setenv("MOVING_SLIDE_CACHE", str(tmp_path))
    real, calls = scenarios.simulation.gains.design, []

    def counting(plant: GeneralisedPlant, method: str, a: float) -> SynthesisResult:
        calls.append((method, a))
        return real(plant, method, a)
    monkeypatch.setattr(scenarios.simulation.gains, "design", counting)
    return tmp_path, calls


def _bump(matrix: np.ndarray) -> np.ndarray:
    changed = np.array(matrix)
    changed[0, 0] += 1e-9
    return changed


CHANGES = [  # (id, plant, method, a, gain changes): each differs from the base in one input
    ("A", dataclasses.replace(PLANT, A=_bump(PLANT.A)), "anisotropic", 0.25, True),
    ("B", dataclasses.replace(PLANT, B=_bump(PLANT.B)), "anisotropic", 0.25, True),
    ("B_xw", dataclasses.replace(PLANT, B_xw=_bump(PLANT.B_xw)), "anisotropic", 0.25, True),
    ("Qy", paper_plant(qy=0.06), "anisotropic", 0.25, True),
    ("Qu", paper_plant(qu=2e-4), "anisotropic", 0.25, True),
    ("Ts", dataclasses.replace(PLANT, Ts=0.02), "anisotropic", 0.25, False),  # same matrices
    ("a", PLANT, "anisotropic", 0.5, True),
    ("method", PLANT, "hinf", 0.25, True),
]


@pytest.mark.parametrize(("plant", "method", "a", "gain_changes"), [c[1:] for c in CHANGES],
                         ids=[c[0] for c in CHANGES])
def test_any_change_of_input_is_a_new_design(plant: GeneralisedPlant, method: str, a: float,
                                             gain_changes: bool, cache: tuple[Path, list[tuple]]) -> None:
    folder, calls = cache
    base = scenarios.simulation.gains.cached_design(PLANT, "anisotropic", 0.25)
    again = scenarios.simulation.gains.cached_design(PLANT, "anisotropic", 0.25)
    assert len(calls) == 1 and len(list(folder.glob("*.json"))) == 1
    np.testing.assert_array_equal(again.Kx, base.Kx)
    changed = scenarios.simulation.gains.cached_design(plant, method, a)
    assert calls == [("anisotropic", 0.25), (method, a)]
    assert len(list(folder.glob("*.json"))) == 2
    assert np.array_equal(changed.Kx, base.Kx) is not gain_changes


def _edit(key: str, edit: Callable[[object], object]) -> Callable[[str], str]:
    def corrupt(text: str) -> str:
        data = json.loads(text)
        data[key] = edit(data[key])
        return json.dumps(data)
    return corrupt


def _first_entry(change: Callable[[float], float]) -> Callable[[list], list]:
    return lambda rows: [[change(rows[0][0]), *rows[0][1:]], *rows[1:]]


CORRUPTIONS = [
    ("garbage", lambda text: "this is not JSON"),
    ("truncated", lambda text: text[: len(text) // 2]),
    ("empty", lambda text: ""),
    ("not-an-object", lambda text: "[1, 2, 3]"),
    ("missing-key", lambda text: json.dumps({k: v for k, v in json.loads(text).items() if k != "norms"})),
    ("Kx-wrong-shape", _edit("Kx", lambda rows: [[1.0]])),
    ("Kx-nan", _edit("Kx", _first_entry(lambda v: float("nan")))),
    ("Kx-tampered", _edit("Kx", _first_entry(lambda v: v * 1.001))),
    ("Kr-tampered", _edit("Kr", _first_entry(lambda v: v + 1e-3))),
    ("other-method", _edit("method", lambda m: "h2")),
    ("other-level", _edit("a", lambda a: a + 1.0)),
]


@pytest.mark.parametrize("corrupt", [c[1] for c in CORRUPTIONS], ids=[c[0] for c in CORRUPTIONS])
def test_a_corrupted_cache_file_is_synthesised_again(corrupt: Callable[[str], str],
                                                     cache: tuple[Path, list[tuple]]) -> None:
    folder, calls = cache
    base = scenarios.simulation.gains.cached_design(PLANT, "anisotropic", 0.25)
    (path,) = folder.glob("*.json")
    path.write_text(corrupt(path.read_text()))
    again = scenarios.simulation.gains.cached_design(PLANT, "anisotropic", 0.25)
    assert len(calls) == 2, "the corrupted file must not be trusted"
    np.testing.assert_array_equal(again.Kx, base.Kx)
    np.testing.assert_array_equal(again.Kr, base.Kr)
    assert json.loads(path.read_text())["Kx"] == base.Kx.tolist()  # rewritten whole
