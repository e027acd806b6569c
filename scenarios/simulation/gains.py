"""Static state-feedback gains for a scenario: synthesised offline (eqs. 23-35) on the robot's
model averaged along the scenario's trajectory (eqs. 39-41 in the paper), cached on disk.

The cache key is a hash of everything the gain depends on — method, a, the averaged A and B,
the weights, Ts and a format version — so a changed plant, weight or level never reuses a
stale gain, and a file that does not hold this plant's verified gain is synthesised again.
Set ``MOVING_SLIDE_CACHE`` to move the cache (default ``~/.cache/moving-slide``) or to
``off`` to disable it.
"""

from __future__ import annotations

import functools
import hashlib
import json
import os
from pathlib import Path

import numpy as np

from controllers.sections import StaticEntry
from robot import MovingSlide, averaged_model
from scenarios.definition.settings import Scenario
from synthesis.plant import GeneralisedPlant
from synthesis.result import SynthesisResult, closed_loop
from synthesis.sysnorm import StateSpace, h2_norm

CACHE_VERSION = 1


@functools.lru_cache(maxsize=16)
def _averaged(scenario_key: tuple) -> tuple[np.ndarray, np.ndarray]:
    trajectory, robot, Ts = scenario_key
    reference = trajectory.sample(Ts)
    return averaged_model(MovingSlide(robot), reference.y, reference.yd, Ts)


def averaged_plant_matrices(scenario: Scenario) -> tuple[np.ndarray, np.ndarray]:
    """(A, B): mean of A_k, B_k of eqs. 37-38 along one traversal of the scenario's S."""
    A, B = _averaged((scenario.trajectory, scenario.robot.parameters, scenario.timing.Ts))  # nominal
    return A.copy(), B.copy()


def model_plant(scenario: Scenario, qy: float, qu: float) -> GeneralisedPlant:
    """The generalised plant (eqs. 1-3, 13) of the averaged model, the scenario's B_xw (default
    I, eq. 41), C = [I 0]."""
    A, B = averaged_plant_matrices(scenario)
    return GeneralisedPlant(A=A, B=B, B_xw=scenario.disturbance.b_xw, C=np.eye(3, 6), Qy=qy,
                            Qu=qu, Ts=scenario.timing.Ts)


def cache_dir() -> Path | None:
    """The cache folder (MOVING_SLIDE_CACHE, default ~/.cache/moving-slide), None when off."""
    setting = os.environ.get("MOVING_SLIDE_CACHE", "")
    if setting.lower() == "off":
        return None
    return Path(setting) if setting else Path.home() / ".cache" / "moving-slide"


def _key(method: str, a: float, plant: GeneralisedPlant) -> str:
    digest = hashlib.sha256()
    digest.update(f"v{CACHE_VERSION}:{method}:{a!r}:{plant.Ts!r}".encode())
    for matrix in (plant.A, plant.B, plant.B_xw, plant.C, plant.Qy, plant.Qu):
        digest.update(np.ascontiguousarray(np.asarray(matrix, dtype=float)).tobytes())
    return digest.hexdigest()[:32]


def _load(path: Path, plant: GeneralisedPlant, method: str, a: float) -> SynthesisResult | None:
    """The cached result, or None (synthesise again) if the file is missing, unreadable, or
    not this plant's verified gain: a corrupted file is never trusted. The check is cheap:
    shapes, finite values, Kr = tracking_gain(Kx) and the stored H2 norm of the closed loop."""
    try:
        data = json.loads(path.read_text())
        result = SynthesisResult(
            method=data["method"], a=data["a"], Kx=np.array(data["Kx"], dtype=float),
            Kr=np.array(data["Kr"], dtype=float), gamma=data["gamma"], status=data["status"],
            iterations=data["iterations"], solve_s=data["solve_s"], wall_s=data["wall_s"],
            norms=data["norms"])
        if (result.method, result.a) != (method, a) or result.Kx.shape != (plant.m_u, plant.n_x):
            return None
        Kr = plant.tracking_gain(result.Kx)
        h2, stored = h2_norm(closed_loop(plant, result.Kx)), float(result.norms["h2"])
        if (result.Kr.shape != Kr.shape or not np.allclose(result.Kr, Kr, rtol=1e-12, atol=0.0)
                or not abs(h2 - stored) <= 1e-9 * stored):
            return None
        return result
    except (OSError, ValueError, KeyError, TypeError, np.linalg.LinAlgError):
        return None  # missing, unreadable or not verifiable: synthesise again


def design(plant: GeneralisedPlant, method: str, a: float) -> SynthesisResult:
    """``synthesis.statefbk.design``, imported on first use: a cached gain needs no cvxpy."""
    from synthesis.statefbk import design as synthesise
    return synthesise(plant, method, a)


def cached_design(plant: GeneralisedPlant, method: str, a: float) -> SynthesisResult:
    """``synthesis.statefbk.design`` through the disk cache."""
    directory = cache_dir()
    path = directory / f"{method}-{_key(method, a, plant)}.json" if directory else None
    if path is not None and path.is_file():
        result = _load(path, plant, method, a)
        if result is not None:
            return result
    result = design(plant, method, a)
    if path is not None:
        try:
            path.parent.mkdir(parents=True, exist_ok=True)
            temporary = path.with_suffix(f".{os.getpid()}.tmp")
            temporary.write_text(json.dumps(result.as_dict()))
            temporary.replace(path)  # atomic: parallel runs never read a half-written file
        except OSError:
            pass  # a read-only cache only costs time
    return result


def scenario_gains(scenario: Scenario, method: str) -> SynthesisResult:
    """The gain of ``method`` (a name of ``synthesis.registry.METHODS``) with the scenario's
    settings for it."""
    entry: StaticEntry = scenario.controllers.entry(method)
    return cached_design(model_plant(scenario, entry.Qy, entry.Qu), method, entry.a)


def design_loop(scenario: Scenario, method: str) -> StateSpace:
    """T_zw (eq. 7) of the static design ``method`` with the scenario's weights for it."""
    entry: StaticEntry = scenario.controllers.entry(method)
    return closed_loop(model_plant(scenario, entry.Qy, entry.Qu), scenario_gains(scenario, method).Kx)


def design_key(scenario: Scenario, method: str) -> str:
    """The identity of the scenario's ``method`` design (its cache key): two scenarios with the
    same key share one gain, so a campaign synthesises it once."""
    entry: StaticEntry = scenario.controllers.entry(method)
    return f"{method}-{_key(method, entry.a, model_plant(scenario, entry.Qy, entry.Qu))}"
