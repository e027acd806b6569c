"""One registry each for controllers and synthesis methods: a new one is a module plus one
registration line, and the CLI, the scenario files, the cache keys and compare follow."""

from __future__ import annotations

import subprocess
import sys
import textwrap
from pathlib import Path

from controllers.registry import CONTROLLERS
from scenarios.definition.settings import CONTROLLERS as SCENARIO_CONTROLLERS
from scenarios.definition.settings import ControllerSettings
from synthesis.registry import METHODS

ROOT = Path(__file__).resolve().parents[1]


def test_the_names_are_the_papers():
    assert list(CONTROLLERS) == ["mpc", "mpc-tuned", "h2", "hinf", "anisotropic"]
    assert list(METHODS) == ["h2", "hinf", "anisotropic"]
    assert SCENARIO_CONTROLLERS == tuple(CONTROLLERS)


def test_every_method_is_a_static_controller_and_every_controller_a_section():
    assert set(METHODS) <= set(CONTROLLERS)
    sections = ControllerSettings()
    for name, registration in CONTROLLERS.items():
        assert isinstance(sections.entry(name), registration.settings_type())
        assert callable(registration.builder())


# A new controller: its module (the class and its builder) ...
ZERO_MODULE = textwrap.dedent('''
    import numpy as np

    class Zero:
        name, horizon = "zero", 0
        def reset(self): pass
        def diagnostics(self): return {}
        def step(self, x, r): return np.zeros(4)

    def build(name, settings, context):
        return Zero()
''')

# ... and one registration line each, made before the packages read them (a fresh interpreter)
NEW_ONES = textwrap.dedent('''
    import json, sys
    import numpy as np
    from synthesis import registry as methods
    methods.METHODS["h2-again"] = methods.Method("synthesis.methods.h2", "the H2 problem again")
    from controllers import registry
    registry.CONTROLLERS["zero"] = registry.Registration("controllers.sections:StaticEntry",
                                                         "zero_controller:build", "u = 0")
    from scenarios.cli.main import build_parser
    from scenarios.definition.settings import load_scenario
    from scenarios.simulation.build import build_controller
    from robot import MovingSlide
    scenario = load_scenario(sys.argv[1])
    commands = build_parser()._subparsers._group_actions[0].choices
    slide = MovingSlide(scenario.robot)
    gain = build_controller("h2-again", scenario, slide)
    h2 = build_controller("h2", scenario, slide)
    print(json.dumps({"run_help": commands["run"].format_help(),
                      "synth_help": commands["synth"].format_help(),
                      "zero_a": scenario.controllers.zero.a,
                      "h2_again_Qy": scenario.controllers.entry("h2-again").Qy,
                      "zero_type": type(build_controller("zero", scenario, slide)).__name__,
                      "same_gain": bool(np.array_equal(gain.Kx, h2.Kx)), "gain_name": gain.name}))
''')


def test_a_new_controller_and_method_are_one_registration_each(tmp_path):
    scenario = tmp_path / "with-new.toml"
    scenario.write_text((ROOT / "scenarios/definition/data/paper-identical.toml").read_text()
                        + "\n[controllers.zero]\na = 0.5\n\n[controllers.h2-again]\nQy = 0.05\n")
    script = tmp_path / "new_ones.py"
    script.write_text(NEW_ONES)
    (tmp_path / "zero_controller.py").write_text(ZERO_MODULE)
    env = {"MOVING_SLIDE_CACHE": str(tmp_path / "cache"), "OPENBLAS_NUM_THREADS": "1",
           "PATH": "", "PYTHONPATH": f"{ROOT}:{tmp_path}"}
    done = subprocess.run([sys.executable, str(script), str(scenario)], capture_output=True,
                          text=True, env=env, timeout=300)
    assert done.returncode == 0, done.stderr
    import json
    out = json.loads(done.stdout)
    assert "zero" in out["run_help"] and "h2-again" in out["run_help"]   # CLI choices
    assert "h2-again" in out["synth_help"]
    assert out["zero_a"] == 0.5 and out["h2_again_Qy"] == 0.05           # its TOML section
    assert out["zero_type"] == "Zero"
    assert out["same_gain"] and out["gain_name"] == "h2-again"           # its own cache key
    assert len(list((tmp_path / "cache").glob("h2-again-*.json"))) == 1
