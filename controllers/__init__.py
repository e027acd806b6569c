"""Controllers: predictive (eqs. 9-20), online-tuned predictive (eqs. 21-22), static feedback (eq. 5).

The names below are imported on first use (PEP 562): reading the registry
(:mod:`controllers.registry`) costs no numerical import, so the CLI's ``--help`` stays fast.
"""

from __future__ import annotations

from moving_slide.lazy import lazy_names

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
__getattr__, __dir__ = lazy_names(__name__, _WHERE)
