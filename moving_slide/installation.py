"""Whether the packages ``robot``, ``controllers``, ``synthesis`` and ``scenarios`` that Python
would import are this project's: robotframework, for one, installs a top-level package named
``robot``, and installed beside moving-slide it silently replaces ours.

The check imports none of them: it asks where each would be imported from
(``importlib.util.find_spec``) and compares that with where this distribution put its
packages, beside :mod:`moving_slide`.
"""

from __future__ import annotations

import importlib.metadata
import importlib.util
from pathlib import Path

from moving_slide import DISTRIBUTION
from moving_slide.errors import MovingSlideError

PACKAGES = ("robot", "controllers", "synthesis", "scenarios")


class NameClash(MovingSlideError):
    """A package of this project is shadowed by another distribution's of the same name."""


def _origin(name: str) -> Path | None:
    spec = importlib.util.find_spec(name)
    return Path(spec.origin).resolve() if spec is not None and spec.origin else None


def check_packages() -> None:
    """``NameClash`` naming the first package that would not be imported from this
    distribution, the distributions that install one of that name, and the fix."""
    home = Path(__file__).resolve().parent.parent
    for name in PACKAGES:
        origin = _origin(name)
        if origin == home / name / "__init__.py":
            continue
        owners = [d for d in importlib.metadata.packages_distributions().get(name, [])
                  if d != DISTRIBUTION]
        by = f" (installed by {', '.join(sorted(set(owners)))})" if owners else ""
        raise NameClash(
            f"the package '{name}' Python imports, {origin or 'none'}, is not {DISTRIBUTION}'s"
            f"{by}; install {DISTRIBUTION} in a virtual environment of its own (in its folder: "
            f"python3 -m venv .venv && . .venv/bin/activate && pip install -e .)")
