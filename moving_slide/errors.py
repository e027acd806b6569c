"""The errors moving-slide raises on purpose, and the exit code the CLI gives each.

==========================  ====  ==========================================================
error                       exit  meaning
==========================  ====  ==========================================================
``BadInput``                2     a setting, file, argument or call is outside what is allowed
                                  (a ``ValueError``: its message names the field, the value
                                  and the allowed range)
``StateError``              3     a state the robot model or a controller cannot take:
                                  non-finite, out of reach, at a singularity (a ``BadInput``);
                                  inside a run it ends the run as *diverged*
``SynthesisError``          4     a synthesis did not give a verified gain (infeasible, not
                                  solved to optimality, failed the independent norm check)
==========================  ====  ==========================================================

A run that diverged returns normally (its log says why) and the CLI exits with 3; Ctrl-C
exits with 130; the machine failing us (a full disk: ``OSError``) with 1. Anything else is a
bug and stays a traceback: it is never reported as bad input or as a divergence.
"""

from __future__ import annotations

import numpy as np

EXIT_BAD_INPUT = 2
EXIT_DIVERGED = 3
EXIT_SYNTHESIS_FAILED = 4
EXIT_INTERRUPTED = 130


class MovingSlideError(Exception):
    """Base of the errors moving-slide raises on purpose."""

    exit_code = 1


class BadInput(MovingSlideError, ValueError):
    """Input outside what is allowed; the message names the field, value and allowed range."""

    exit_code = EXIT_BAD_INPUT


class StateError(BadInput):
    """A state the robot model or a controller cannot take (non-finite, out of reach, at a
    singularity). The stepping loop ends a run with it as diverged."""

    exit_code = EXIT_DIVERGED


class SingularMatrixError(StateError, np.linalg.LinAlgError):
    """A factorisation failed at a state (a singular or indefinite matrix): a ``StateError``
    that is also numpy's ``LinAlgError``."""


class SynthesisError(MovingSlideError):
    """A synthesis did not give a verified gain: the convex problem was infeasible or not
    solved to optimality, or its gain failed the independent norm check."""

    exit_code = EXIT_SYNTHESIS_FAILED
