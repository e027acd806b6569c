"""The settings a run was made with, as short labelled strings: what the recording's run
panel and the comparison figure's title show (the JSON output carries the whole scenario).

Examples
--------
>>> from scenarios.definition.settings import load_scenario
>>> run_settings(load_scenario("paper-identical"), "mpc", 1)["MPC"]
'Np 10, Qy 0.05, Qu 0.0001, preview off, model sdc'
"""

from __future__ import annotations

import dataclasses

from controllers.mpc import MPCSettings
from controllers.sections import StaticEntry
from controllers.tuned_mpc import TunedMPCSettings
from scenarios.definition.disturbances.streams import StreamSettings
from scenarios.definition.settings import Scenario

_SHARED = {f.name for f in dataclasses.fields(StreamSettings)}


def _weight(value: object) -> str:
    return f"{value:g}" if isinstance(value, (int, float)) else "matrix " + str(value)


def controller_settings(scenario: Scenario, controller: str) -> str:
    """One line: the weights, Np and a of ``controller``'s entry."""
    entry = scenario.controllers.entry(controller)
    if isinstance(entry, MPCSettings):
        text = (f"Np {entry.horizon}, Qy {_weight(entry.Qy)}, Qu {_weight(entry.Qu)}, "
                f"preview {'on' if entry.preview else 'off'}, model {entry.model}"
                + (", constrained" if entry.constrained else ""))
        if isinstance(entry, TunedMPCSettings):
            nominal = f"{entry.nominal_error_std:g}" if entry.nominal_error_std else "from the noise"
            text += (f", tuned: forgetting {entry.forgetting:g}, q_y in [{entry.q_y_min:g}, "
                     f"{entry.q_y_max:g}], nominal error std {nominal}")
        return text
    assert isinstance(entry, StaticEntry)
    return f"Qy {entry.Qy:g}, Qu {entry.Qu:g}, a {entry.a:g}"


def differences(settings: object) -> str:
    """The fields of a settings dataclass that differ from its defaults, or 'nominal'."""
    nominal = type(settings)()
    changed = [f"{f.name} {getattr(settings, f.name)!r} (nominal {getattr(nominal, f.name)!r})"
               for f in dataclasses.fields(settings) if getattr(settings, f.name) != getattr(nominal, f.name)]
    return ", ".join(changed) or "nominal"


def robot_differences(scenario: Scenario) -> str:
    """The ``[robot]`` the controllers and MuJoCo share, then the ``[plant]`` differences only
    the simulated robot has; 'nominal' for the default robot."""
    shared, plant = differences(scenario.robot), differences(scenario.plant)
    if plant == "nominal":
        return shared
    return f"{shared}; simulated robot only: {plant}"


def _stream(name: str, stream: StreamSettings) -> str:
    """One stream: its kind, std, the fields of its kind (mean anisotropy, design, ...) and
    its amplified windows."""
    own = [f"{f.name} {getattr(stream, f.name)!r}" for f in dataclasses.fields(stream)
           if f.name not in _SHARED]
    std = f"{stream.std:g}" if isinstance(stream.std, (int, float)) else str(list(stream.std))
    text = f"{name} {stream.kind} std {std}" + "".join(f", {item}" for item in own)
    if stream.windows and stream.amplification != 1.0:
        windows = ", ".join(f"{a:g}-{b:g}" for a, b in stream.windows)
        text += (f", x{stream.amplification:g} in {windows} s"
                 + (" of every traversal" if stream.every_traversal else ""))
    return text


def noise_settings(scenario: Scenario) -> str:
    """The active disturbance streams of ``[disturbance]`` (or 'none')."""
    disturbance = scenario.disturbance
    return "; ".join(_stream(name, getattr(disturbance, name)) for name in disturbance.active()) or "none"


def run_settings(scenario: Scenario, controller: str, seed: int, *, registered: bool = True) -> dict[str, str]:
    """Label -> value of every setting that decides the run of ``controller``; ``registered``
    False: a controller object of the caller's, whose settings are not the scenario's."""
    timing = scenario.timing
    if registered:
        label = {"mpc": "MPC", "mpc-tuned": "tuned MPC"}.get(controller, f"{controller} gain")
        entry = controller_settings(scenario, controller)
    else:
        label, entry = controller, "the caller's own controller object (settings not in the scenario)"
    return {
        "seed": str(seed),
        label: entry,
        "timing": f"Ts {timing.Ts:g} s, physics step {timing.physics_step:g} s, {timing.integrator}",
        "disturbance": noise_settings(scenario),
        "robot": robot_differences(scenario),
        "repeat": str(scenario.repeat),
    }


def title_settings(scenario: Scenario, controllers: tuple[str, ...], seed: int) -> str:
    """The settings of a comparison in two lines (a figure's title); controllers with the same
    settings share one entry."""
    groups: dict[str, list[str]] = {}
    for name in controllers:
        groups.setdefault(controller_settings(scenario, name), []).append(name)
    t = scenario.timing
    return (f"{scenario.name}, seed {seed}: Ts {t.Ts:g} s ({t.integrator}), {noise_settings(scenario)}, "
            f"robot {robot_differences(scenario)}\n"
            + "; ".join(f"{', '.join(names)}: {text}" for text, names in groups.items()))
