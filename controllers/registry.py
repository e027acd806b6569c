"""The controllers, by name: one line each.

A registration names, as ``"module:attribute"``, the controller's settings section (the
dataclass of ``[controllers.NAME]`` in a scenario file: the controller's own settings) and
its builder ``(name, settings, BuildContext) -> Controller`` (see :mod:`controllers.builders`:
the context is what the scenario supplies, the sampling period, the robot's model, static
gains). The static controllers are one per synthesis method of :mod:`synthesis.registry`, so
a new method is a new controller with no line here. The CLI's choices, the scenario files'
sections, ``compare`` and the benchmarks all read ``CONTROLLERS``. Reading the names imports
nothing numerical (the CLI's ``--help``); the targets are imported on first use.
"""

from __future__ import annotations

import importlib
from dataclasses import dataclass
from typing import Any

from synthesis.registry import METHODS


def _resolve(target: str) -> Any:
    module, _, attribute = target.partition(":")
    return getattr(importlib.import_module(module), attribute)


@dataclass(frozen=True)
class Registration:
    """A controller by name: its settings section and its builder, as "module:attribute"."""

    settings: str
    build: str
    summary: str

    def settings_type(self) -> type:
        """The dataclass of the controller's ``[controllers.NAME]`` section."""
        return _resolve(self.settings)

    def builder(self):
        """``(name, settings, BuildContext) -> Controller``."""
        return _resolve(self.build)


CONTROLLERS: dict[str, Registration] = {
    "mpc": Registration("controllers.mpc:MPCSettings", "controllers.builders:mpc",
                        "predictive control, re-linearised every step (eqs. 9-20)"),
    "mpc-tuned": Registration("controllers.tuned_mpc:TunedMPCSettings", "controllers.builders:tuned_mpc",
                              "predictive control with Q_y tuned online (eqs. 21-22)"),
    **{method: Registration("controllers.sections:StaticEntry", "controllers.builders:static",
                            f"static state feedback, {spec.summary}")
       for method, spec in METHODS.items()},
}
