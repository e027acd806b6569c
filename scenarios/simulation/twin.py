"""The noise-free twin of a run: the same scenario and controller with every disturbance off.

Its error is the deterministic part of the run's error (the lag behind the moving
reference); the run minus its twin is the disturbance response (the error split of
:mod:`scenarios.evaluation.split`). A twin depends on neither the seed nor the disturbances,
so it is computed once per (scenario, controller): kept in memory for the process and on disk
under the cache folder (``<cache>/twins/``, like the gains), keyed by a hash of the resolved
scenario with its disturbances off. The tuned MPC's nominal prediction-error std, derived
from the measurement noise when not set, is resolved before the noise is switched off.
"""

from __future__ import annotations

import dataclasses
import hashlib
import os
from dataclasses import dataclass
from typing import TYPE_CHECKING

import numpy as np

from robot import MovingSlide
from scenarios.definition.reference import scenario_reference
from scenarios.definition.settings import Scenario
from scenarios.simulation.build import build_controller, nominal_error_std
from scenarios.simulation.gains import cache_dir
from scenarios.simulation.loop import simulate

if TYPE_CHECKING:  # annotations only
    from synthesis.result import SynthesisResult

TWIN_VERSION = 1
_MEMORY: dict[str, Twin] = {}
_MEMORY_SIZE = 32


@dataclass(frozen=True)
class Twin:
    """What the split needs of the noise-free run: its steps' pose, velocity and torques."""

    y: np.ndarray    # (N, 3)
    yd: np.ndarray   # (N, 3)
    u: np.ndarray    # (N, 4)
    status: str


def twin_scenario(scenario: Scenario, controller: str = "mpc-tuned") -> Scenario:
    """The scenario with every disturbance off; the tuned MPC's nominal std resolved for
    ``mpc-tuned`` and set to 1 for the others, which never read it (so their key does not
    move with the measurement noise)."""
    tuned = scenario.controllers.mpc_tuned
    if controller != "mpc-tuned":
        tuned = dataclasses.replace(tuned, nominal_error_std=1.0)
    elif tuned.nominal_error_std is None:
        tuned = dataclasses.replace(tuned, nominal_error_std=nominal_error_std(scenario))
    controllers = dataclasses.replace(scenario.controllers, mpc_tuned=tuned)
    return dataclasses.replace(scenario, name="twin", description="", seed=0, baseline="",
                               disturbance=scenario.disturbance.off(), controllers=controllers)


def twin_seed(scenario: Scenario, seed: int) -> int:
    """The seed a twin runs with: the run's when the robot is randomised per seed (``[plant]
    randomise``: the twin must be the same robot), else 0 (nothing else draws from it)."""
    return seed if scenario.plant.randomise else 0


def twin_key(scenario: Scenario, controller: str, seed: int = 0) -> str:
    """Hash of the resolved, disturbance-free scenario, the controller's name and the twin's
    seed (:func:`twin_seed`)."""
    text = f"v{TWIN_VERSION}:{controller}:{twin_seed(scenario, seed)}:{twin_scenario(scenario, controller)!r}"
    return hashlib.sha256(text.encode()).hexdigest()[:32]


def _load(path) -> Twin | None:
    try:
        with np.load(path, allow_pickle=False) as data:
            twin = Twin(y=data["y"], yd=data["yd"], u=data["u"], status=str(data["status"]))
        n = twin.y.shape[0]
        if twin.yd.shape != (n, 3) or twin.u.shape != (n, 4) or twin.y.shape != (n, 3):
            return None
        return twin
    except (OSError, ValueError, KeyError):
        return None  # missing or unreadable: simulate again


def noise_free_twin(scenario: Scenario, controller: str, gains: SynthesisResult | None = None,
                    seed: int = 0) -> Twin:
    """The twin of (scenario, controller) for a run with ``seed``, from memory, the disk cache or
    a fresh run (a static controller with ``gains`` when the caller has them)."""
    key = twin_key(scenario, controller, seed)
    if key in _MEMORY:
        return _MEMORY[key]
    folder = cache_dir()
    path = folder / "twins" / f"{controller}-{key}.npz" if folder else None
    twin = _load(path) if path is not None and path.is_file() else None
    if twin is None:
        quiet = twin_scenario(scenario, controller)
        slide = MovingSlide(quiet.robot.parameters)
        log = simulate(quiet, build_controller(controller, quiet, slide, gains), twin_seed(scenario, seed), slide,
                       scenario_reference(quiet))
        twin = Twin(y=log.y, yd=log.yd, u=log.u, status=log.status)
        if path is not None and log.status != "interrupted":
            try:
                path.parent.mkdir(parents=True, exist_ok=True)
                temporary = path.with_name(f".{path.stem}.{os.getpid()}.npz")
                np.savez(temporary, y=twin.y, yd=twin.yd, u=twin.u, status=np.array(twin.status))
                temporary.replace(path)   # atomic: parallel runs never read a half-written file
            except OSError:
                pass  # a read-only cache only costs time
    if twin.status != "interrupted":
        if len(_MEMORY) >= _MEMORY_SIZE:
            _MEMORY.pop(next(iter(_MEMORY)))
        _MEMORY[key] = twin
    return twin
