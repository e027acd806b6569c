"""Controllers: predictive (eqs. 9-20), online-tuned predictive (eqs. 21-22), static feedback (eq. 5).

The names below are imported on first use (PEP 562): reading the registry
(:mod:`controllers.registry`) costs no numerical import, so the CLI's ``--help`` stays fast.
"""

from __future__ import annotations

import importlib

_WHERE = {
    "Controller": "controllers.base",
    "MPC": "controllers.mpc",
    "MPCSettings": "controllers.mpc",
    "StaticFeedback": "controllers.static_feedback",
    "TunedMPC": "controllers.tuned_mpc",
    "TunedMPCSettings": "controllers.tuned_mpc",
    "constant_reference_gains": "controllers.mpc",
    "measurement_noise_error_std": "controllers.tuned_mpc",
}

__all__ = sorted(_WHERE)


def __getattr__(name: str):
    if name in _WHERE:
        value = getattr(importlib.import_module(_WHERE[name]), name)
        globals()[name] = value
        return value
    raise AttributeError(f"module 'controllers' has no attribute {name!r}")


def __dir__() -> list[str]:
    return sorted(set(globals()) | set(_WHERE))
