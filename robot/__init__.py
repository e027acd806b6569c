"""The Moving Slide robot: parameters, kinematics, nominal model (eqs. 36-40), MuJoCo plant."""

from robot.averaged import averaged_model
from robot.differences import PlantDifferences
from robot.parameters import SlideParameters
from robot.plant import MujocoPlant
from robot.slide import MovingSlide

__all__ = ["MovingSlide", "MujocoPlant", "PlantDifferences", "SlideParameters", "averaged_model"]
