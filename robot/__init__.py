"""The Moving Slide robot: parameters, kinematics, nominal model (eqs. 36-40), MuJoCo plant.

The names below are imported on first use (PEP 562), so that ``robot.parameters`` or
``robot.kinematics`` cost neither MuJoCo nor Pinocchio: the CLI's ``--help`` and ``synth``
need neither.
"""

from __future__ import annotations

import importlib

_WHERE = {
    "MovingSlide": "robot.slide",
    "MujocoPlant": "robot.plant",
    "PlantDifferences": "robot.differences",
    "SlideParameters": "robot.parameters",
    "averaged_model": "robot.averaged",
}

__all__ = sorted(_WHERE)


def __getattr__(name: str):
    if name in _WHERE:
        value = getattr(importlib.import_module(_WHERE[name]), name)
        globals()[name] = value
        return value
    raise AttributeError(f"module 'robot' has no attribute {name!r}")


def __dir__() -> list[str]:
    return sorted(set(globals()) | set(_WHERE))
