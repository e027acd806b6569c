"""Campaign files: validated whole before anything runs, one line per bad key or value."""

from __future__ import annotations

from pathlib import Path

import pytest

from scenarios.definition.campaign import (
    MAX_RUNS,
    campaign_from_dict,
    load_campaign,
    scenario_digest,
    shipped_campaigns,
)
from scenarios.definition.settings import CONTROLLERS, load_scenario


def make(**document):
    document.setdefault("scenario", "paper-identical")
    return campaign_from_dict(document, "test.toml")


def test_grid_is_the_cartesian_product_and_zip_varies_together() -> None:
    c = make(controllers=["h2", "hinf"], seeds={"from": 3, "count": 2},
             grid={"controllers.h2.Qy": [0.05, 0.1], "controllers.anisotropic.a": [0.1, 1.0, 4.0]},
             zip={"disturbance.measurement.std": [1e-5, 2e-5], "disturbance.measurement.amplification": [2.0, 5.0]})
    assert len(c.cells) == 2 * 3 * 2 and c.runs == 12 * 2 * 2
    assert c.seeds == (3, 4) and c.controllers == ("h2", "hinf")
    assert c.axes == ("controllers.h2.Qy", "controllers.anisotropic.a", "disturbance.measurement.std",
                      "disturbance.measurement.amplification")
    for cell in c.cells:
        values = dict(cell.values)
        s = cell.scenario
        assert s.controllers.h2.Qy == values["controllers.h2.Qy"]
        assert s.controllers.anisotropic.a == values["controllers.anisotropic.a"]
        assert s.disturbance.measurement.std == values["disturbance.measurement.std"]
        # zipped: varied together, never crossed
        assert (values["disturbance.measurement.std"], values["disturbance.measurement.amplification"]) in {(1e-5, 2.0), (2e-5, 5.0)}


def test_hyphenated_controller_keys_and_defaults() -> None:
    c = make(grid={"controllers.mpc-tuned.forgetting": [0.9, 0.95]})
    assert [cell.scenario.controllers.mpc_tuned.forgetting for cell in c.cells] == [0.9, 0.95]
    assert c.controllers == CONTROLLERS and c.seeds == (1,)


def test_a_list_of_scenarios_is_an_axis() -> None:
    c = load_campaign("paper-claims")
    assert c.axes == ("scenario",) and [cell.scenario.name for cell in c.cells] == ["paper-identical", "paper-best"]
    assert c.runs == 2 * 5 * 30
    assert "paper-claims" in shipped_campaigns()


def test_digest_depends_on_settings_not_on_names() -> None:
    a = load_scenario("paper-identical")
    assert scenario_digest(a) == scenario_digest(type(a)(**{**a.__dict__, "name": "other"}))
    assert make(seeds=[1]).digest != make(seeds=[2]).digest
    assert make(seeds=[1]).digest == make(seeds=[1]).digest


@pytest.mark.parametrize("document, message", [
    ({"grid": {"plant.nothing": [1.0]}}, "'plant.nothing' is not a scenario field: plant has no 'nothing'"),
    ({"grid": {"robots.mass": [1.0]}}, "'robots.mass' is not a scenario field: the scenario has no 'robots'"),
    ({"grid": {"disturbance.measurement.sdt": [1.0]}}, "did you mean 'std'"),
    ({"grid": {"disturbance": [1.0]}}, "'disturbance' is a table; name one of its fields"),
    ({"grid": {"disturbance.measurement.std.x": [1.0]}}, "disturbance.measurement.std is a value, not a table"),
    ({"grid": {"disturbance.measurement.std": 1.0}}, "expected a list of values, got 1.0"),
    ({"grid": {"disturbance.measurement.std": []}}, "the list is empty"),
    ({"grid": {"disturbance.measurement.std": ["loud"]}}, 'grid."disturbance.measurement.std"[0]: expected'),
    ({"grid": {"disturbance.measurement.std": [-1.0]}}, "std: must be a finite number >= 0"),
    ({"grid": {"seed": [1]}, "zip": {"seed": [2]}}, "also in [grid]"),
    ({"zip": {"disturbance.measurement.std": [1e-5, 2e-5], "disturbance.measurement.amplification": [2.0]}},
     "every list must have the same length"),
    ({"grid": {"scenario": ["x"]}}, "top-level 'scenario = [...]'"),
    ({"controllers": ["hinv"]}, "controllers[0]: 'hinv' is unknown (did you mean 'hinf'?)"),
    ({"controllers": ["h2", "h2"]}, "each controller once"),
    ({"seeds": {"from": -1, "count": 2}}, "seeds.from: must be an integer in [0,"),
    ({"seeds": {"from": 1, "count": 0}}, "seeds.count: must be an integer in [1,"),
    ({"seeds": [1, 1]}, "each seed once"),
    ({"seeds": "all"}, "seeds: expected"),
    ({"sceanrio": "x"}, "sceanrio: unknown key (did you mean 'scenario'?)"),
    ({"scenario": "nope"}, "scenario = 'nope': unknown scenario 'nope'"),
    ({"grid": {"timing.Ts": [0.01, 0.0015]}}, "cell 1 (timing.Ts=0.0015): "),
])
def test_bad_input_is_one_line_naming_the_key(document: dict, message: str) -> None:
    with pytest.raises(ValueError) as caught:
        make(**document)
    text = str(caught.value)
    assert "\n" not in text and text.startswith("test.toml: ")
    assert message in text


def test_too_many_runs_is_refused_with_the_count_before_building_scenarios() -> None:
    with pytest.raises(ValueError, match=r"has 1,500,000 runs .* allowed <= 1,000,000"):
        make(controllers=["h2"], seeds={"from": 0, "count": 1500}, grid={"disturbance.measurement.amplification":
                                                                         [float(i) for i in range(1, 1001)]})
    assert MAX_RUNS == 1_000_000


def test_scenario_paths_are_relative_to_the_campaign_file(tmp_path: Path) -> None:
    (tmp_path / "mine.toml").write_text('name = "mine"\n[disturbance.measurement]\nstd = 1e-5\n')
    (tmp_path / "c.toml").write_text('scenario = "mine.toml"\ncontrollers = ["h2"]\n')
    c = load_campaign(str(tmp_path / "c.toml"))
    assert c.cells[0].scenario.disturbance.measurement.std == 1e-5
    with pytest.raises(ValueError, match="does not exist"):
        load_campaign(str(tmp_path / "missing.toml"))
    with pytest.raises(ValueError, match="unknown campaign 'paper-claim' \\(did you mean 'paper-claims'"):
        load_campaign("paper-claim")


def test_a_kind_specific_field_of_a_polymorphic_table_is_an_axis() -> None:
    """`disturbance.process.a` exists only for the worst-case kind the scenario's stream has."""
    c = load_campaign("anisotropy-sweep")
    levels = [(cell.scenario.controllers.anisotropic.a, cell.scenario.disturbance.process.a) for cell in c.cells]
    assert levels == [(a, a) for a in (0.01, 0.1, 0.25, 1.0, 4.0, 16.0)]
    with pytest.raises(ValueError, match="disturbance.process has no 'b'"):
        make(grid={"disturbance.process.b": [1.0]})
