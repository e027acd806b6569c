"""Scenario files: the shipped ones load with the paper's settings; bad files are refused
with one line naming the field and the allowed range."""

from __future__ import annotations

import math

import pytest

from scenarios.definition.settings import load_scenario, scenario_from_dict, shipped_scenarios


def test_shipped_scenarios_hold_the_papers_settings():
    assert {"paper-identical", "paper-best"} <= set(shipped_scenarios())
    identical, best = load_scenario("paper-identical"), load_scenario("paper-best")
    for s in (identical, best):
        assert s.timing.Ts == 0.01 and s.timing.substeps == 10
        m = s.disturbance.measurement
        assert m.std == 5e-5 and m.amplification == 10.0 and m.kind == "white"
        assert m.windows == ((2.2, 3.2), (4.2, 5.2), (6.2, 7.2))
        assert s.disturbance.active() == ("measurement",)
        assert s.controllers.mpc.horizon == 10 and s.controllers.mpc.Qu == 1e-4
        assert s.controllers.anisotropic.a == 0.25
        assert math.isclose(s.duration, 9.0)
    assert identical.controllers.mpc.Qy == 0.05 and not identical.controllers.mpc.preview
    for name in ("h2", "hinf", "anisotropic"):
        assert identical.controllers.entry(name).Qy == 0.05
        assert identical.controllers.entry(name).Qu == 1e-4
        assert best.controllers.entry(name).Qy == 0.7
        assert best.controllers.entry(name).Qu == 5e-5
    assert best.controllers.mpc_tuned.preview and best.baseline == "paper-identical"


@pytest.mark.parametrize(
    ("table", "message"),
    [
        ({"timing": {"Ts": 0.0}}, r"timing: Ts: must be a finite number > 0"),
        ({"timing": {"Ts": 0.0105}}, r"whole multiple .* physics_step"),
        ({"timing": {"TS": 0.01}}, r"timing.TS: unknown key \(did you mean 'Ts'\?\)"),
        ({"disturbance": {"measurement": {"std": -1.0}}}, r"disturbance.measurement: std: must be a finite number >= 0"),
        ({"disturbance": {"measurement": {"windows": [[3.0, 2.0]]}}}, r"measurement: windows\[0\]: must be \[start, end\]"),
        ({"disturbance": {"process": {"windows": [[2.0, 4.0], [3.0, 5.0]]}}}, r"windows\[1\].*overlaps"),
        ({"disturbance": {"measurement": {"windows": [[8.0, 12.0]]}}}, r"disturbance.measurement.windows\[0\].*ends after the run"),
        ({"disturbance": {"measurement": {"amplification": "ten"}}}, r"disturbance.measurement.amplification: expected a number, got 'ten'"),
        ({"controllers": {"mpc": {"horizon": 0}}}, r"controllers.mpc: .*horizon = 0: must be an integer >= 1"),
        ({"controllers": {"mpc": {"Qy": -1.0}}}, r"controllers.mpc: .*Qy = -1.0: must be a finite scalar > 0"),
        ({"controllers": {"mpc-tuned": {"q_y_min": 0.2, "q_y_max": 0.1}}}, r"q_y_min, q_y_max"),
        ({"controllers": {"h2": {"Qu": 0.0}}}, r"controllers.h2: Qu: must be a finite number > 0"),
        ({"controllers": {"anisotropic": {"a": -0.5}}}, r"controllers.anisotropic: a: must be a finite number >= 0"),
        ({"controllers": {"lqr": {}}}, r"controllers.lqr: unknown key"),
        ({"trajectory": {"radius": 0.4}}, r"trajectory: .*segment"),
        ({"robot": {"crank_length": -0.2}}, r"robot: crank_length = -0.2: must lie in"),
        ({"seed": "one"}, r"seed: expected an integer, got 'one'"),
        ({"repeat": 0}, r"repeat: must be an integer >= 1"),
    ],
)
def test_bad_scenarios_name_the_field(table, message):
    with pytest.raises(ValueError, match=message):
        scenario_from_dict({"name": "bad", **table}, "bad.toml")


def test_unknown_name_and_bad_files(tmp_path):
    with pytest.raises(ValueError, match=r"unknown scenario 'paper-identicl' \(did you mean 'paper-identical'\?\)"):
        load_scenario("paper-identicl")
    with pytest.raises(ValueError, match=r"does not exist"):
        load_scenario(str(tmp_path / "missing.toml"))
    broken = tmp_path / "broken.toml"
    broken.write_text("[timing\nTs = 0.01\n")
    with pytest.raises(ValueError, match=r"broken.toml: TOML syntax error"):
        load_scenario(str(broken))
    mine = tmp_path / "mine.toml"
    mine.write_text("[disturbance.measurement]\nstd = 1e-4\n")
    scenario = load_scenario(str(mine))
    assert scenario.name == "mine" and scenario.disturbance.measurement.std == 1e-4


def test_the_mpc_sections_are_the_controllers_own_settings():
    """[controllers.mpc] and [controllers.mpc-tuned] are read into MPCSettings and
    TunedMPCSettings directly; their Ts is the scenario's timing.Ts, never set there."""
    from controllers import MPCSettings, TunedMPCSettings
    from robot import MovingSlide
    from scenarios.simulation.build import build_controller

    scenario = scenario_from_dict({"name": "fast", "timing": {"Ts": 0.005},
                                   "controllers": {"mpc-tuned": {"forgetting": 0.9}}}, "test")
    mpc, tuned = scenario.controllers.mpc, scenario.controllers.mpc_tuned
    assert type(mpc) is MPCSettings and type(tuned) is TunedMPCSettings
    assert mpc.Ts == tuned.Ts == 0.005 and tuned.forgetting == 0.9
    assert tuned.nominal_error_std is None                       # derived when built
    built = build_controller("mpc-tuned", scenario, MovingSlide(scenario.robot))
    assert built.settings.Ts == 0.005 and built.nominal_error_std > 0.0
    with pytest.raises(ValueError, match=r"controllers.mpc.Ts: unknown key.*allowed: horizon, Qy, Qu, preview, "):
        scenario_from_dict({"name": "x", "controllers": {"mpc": {"Ts": 0.02}}}, "test")
