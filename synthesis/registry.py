"""The synthesis methods, by name: one line each.

A method is a module (see :mod:`synthesis.methods`) that states its convex problem; adding
one is that module plus one line in ``METHODS``. The CLI's ``synth --method`` choices, the
static controllers of a scenario (``[controllers.NAME]``), the gain cache and the
benchmarks all read this table. It imports nothing: reading the names costs no cvxpy.
"""

from __future__ import annotations

import importlib
from dataclasses import dataclass
from types import ModuleType

from moving_slide.errors import BadInput


@dataclass(frozen=True)
class Method:
    """A registered method: the module of its convex problem and a one-line summary."""

    module: str
    summary: str


METHODS: dict[str, Method] = {
    "h2": Method("synthesis.methods.h2", "min ||T_zw||_2 (the discrete LQR gain)"),
    "hinf": Method("synthesis.methods.hinf", "min ||T_zw||_inf (bounded real lemma)"),
    "anisotropic": Method("synthesis.methods.anisotropic",
                          "min anisotropic norm at mean anisotropy a (eqs. 28, 31-35)"),
}


def check_method(name: str) -> str:
    """``name`` if it is a registered method, else ValueError listing the allowed ones."""
    if name not in METHODS:
        raise BadInput(f"method: must be one of {', '.join(METHODS)}, got {name!r}")
    return name


def method_module(name: str) -> ModuleType:
    """The module of method ``name`` (imported on first use)."""
    return importlib.import_module(METHODS[check_method(name)].module)
