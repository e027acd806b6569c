"""The base every package of moving-slide may import: its errors (:mod:`moving_slide.errors`)
and its range checks (:mod:`moving_slide.checks`).

``robot``, ``synthesis`` and ``controllers`` are independent of one another at the bottom of
the layering (docs/ARCHITECTURE.md), so what all of them share cannot live in any of them:
it lives here, and this package imports nothing of the project.
"""

DISTRIBUTION = "moving-slide"
"""The distribution that installs this package and robot, controllers, synthesis, scenarios."""
