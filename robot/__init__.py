"""The Moving Slide robot: parameters, kinematics, nominal model (eqs. 36-40), MuJoCo plant.

The names below are imported on first use (PEP 562), so that ``robot.parameters`` or
``robot.kinematics`` cost neither MuJoCo nor Pinocchio: the CLI's ``--help`` and ``synth``
need neither.
"""

from __future__ import annotations

from moving_slide.lazy import lazy_names

_WHERE = {
    "MovingSlide": "robot.slide",
    "MujocoPlant": "robot.plant",
    "PlantDifferences": "robot.differences",
    "SlideParameters": "robot.parameters",
    "averaged_model": "robot.averaged",
}

__all__ = sorted(_WHERE)
__getattr__, __dir__ = lazy_names(__name__, _WHERE)
