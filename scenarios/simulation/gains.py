"""Static state-feedback gains for a scenario: synthesised offline (eqs. 23-35) on the robot's
model averaged along the scenario's trajectory (eqs. 39-41 in the paper), cached on disk.

The cache key is a hash of everything the gain depends on — method, a, the averaged A and B,
the weights, Ts and a format version — so a changed plant, weight or level never reuses a
stale gain. Set ``MOVING_SLIDE_CACHE`` to move the cache (default ``~/.cache/moving-slide``)
or to ``off`` to disable it.

**Across machines.** The averaged A and B are rounded to 1e-12 of their largest entry
(``SIGNIFICANT_DIGITS`` = 12) before they are hashed *and* before they are synthesised on:
OpenBLAS kernels (``OPENBLAS_CORETYPE``) sum the average in different orders, and A, B then
differ in the last bits (measured: up to 4e-19 in A, 6e-17 in B between SkylakeX, Haswell,
Sandybridge and Prescott: four different A), which without rounding gave other keys and
other gains (the flat H-infinity optimum moved Kx by 8e-4 relative). Rounded, the design
problem is the same numbers on every machine unless an entry lies within 1e-16 of a grid
boundary (odds ~1e-4 per entry, ~1 % per plant).

**Trust.** A cache file is used only if it is bound to its key by content: it stores the
key it was written for (hash of the design problem, method included), which must be the key
asked for, and its gain must pass the method's cheap certificate on this plant: Kr =
tracking_gain(Kx), the stored H2 norm recomputed, and the optimality of the method against
the H2 design's Riccati optimum (the discrete LQR, ``scipy.linalg.solve_discrete_are``): an
H2 gain attains the Riccati optimum ||T_zw||_2 = sqrt(trace(B_xw' P B_xw)); an H-infinity
gain has a lower H-infinity norm than the Riccati gain has. Anything else is synthesised
again.
"""

from __future__ import annotations

import functools
import hashlib
import json
import os
from pathlib import Path

import numpy as np
import scipy.linalg

from controllers.sections import StaticEntry
from robot import MovingSlide, averaged_model
from scenarios.definition.files import write_text_atomically
from scenarios.definition.settings import Scenario
from synthesis.plant import GeneralisedPlant
from synthesis.result import SynthesisResult, closed_loop
from synthesis.sysnorm import StateSpace, h2_norm, hinf_norm

CACHE_VERSION = 2  # 2: rounded design problem, key stored in the file
SIGNIFICANT_DIGITS = 12
OPTIMALITY_RTOL = 1e-6  # solver tolerance (Clarabel, 1e-8 on the LMIs) with room to spare


def rounded(matrix: np.ndarray, digits: int = SIGNIFICANT_DIGITS) -> np.ndarray:
    """``matrix`` on the grid 10^(e - digits), e the decade of its largest entry: rounding
    relative to the matrix, since kernels differ by an absolute last bit of the sum (a 7e-12
    entry of A moved by 2e-12 of itself, 4e-19 of A's scale)."""
    matrix = np.asarray(matrix, dtype=float)
    largest = float(np.abs(matrix).max(initial=0.0))
    if largest == 0.0 or not np.isfinite(largest):
        return matrix.copy()
    quantum = 10.0 ** (np.floor(np.log10(largest)) - digits)
    return np.round(matrix / quantum) * quantum


@functools.lru_cache(maxsize=16)
def _averaged(scenario_key: tuple) -> tuple[np.ndarray, np.ndarray]:
    trajectory, robot, Ts = scenario_key
    reference = trajectory.sample(Ts)
    return averaged_model(MovingSlide(robot), reference.y, reference.yd, Ts)


def averaged_plant_matrices(scenario: Scenario) -> tuple[np.ndarray, np.ndarray]:
    """(A, B): mean of A_k, B_k of eqs. 37-38 along one traversal of the scenario's S, rounded
    to ``SIGNIFICANT_DIGITS`` (the same numbers whatever the BLAS kernel)."""
    A, B = _averaged((scenario.trajectory, scenario.robot.parameters, scenario.timing.Ts))  # nominal
    return rounded(A), rounded(B)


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


def _riccati_h2(plant: GeneralisedPlant) -> tuple[np.ndarray, float]:
    """The H2-optimal gain and norm of ``plant`` by the discrete Riccati equation (the LQR with
    cost z'z = x' C_zx' C_zx x + 2 x' C_zx' D_zu u + u' D_zu' D_zu u, eq. 13)."""
    C, D = plant.C_zx, plant.D_zu
    R = D.T @ D
    P = scipy.linalg.solve_discrete_are(plant.A, plant.B, C.T @ C, R, s=C.T @ D)
    Kx = -np.linalg.solve(R + plant.B.T @ P @ plant.B, plant.B.T @ P @ plant.A + D.T @ C)
    return Kx, float(np.sqrt(np.trace(plant.B_xw.T @ P @ plant.B_xw)))


def certified(result: SynthesisResult, plant: GeneralisedPlant, method: str) -> bool:
    """Whether ``result`` is a verified ``method`` gain of ``plant`` (the cheap certificate of
    the module docstring); False, never an exception, for anything that is not."""
    if result.Kx.shape != (plant.m_u, plant.n_x) or not np.isfinite(result.Kx).all():
        return False
    Kr = plant.tracking_gain(result.Kx)
    if result.Kr.shape != Kr.shape or not np.allclose(result.Kr, Kr, rtol=1e-12, atol=0.0):
        return False
    loop = closed_loop(plant, result.Kx)
    h2, stored = h2_norm(loop), float(result.norms["h2"])
    if not abs(h2 - stored) <= 1e-9 * stored:
        return False
    riccati_gain, optimum = _riccati_h2(plant)
    if not h2 >= optimum * (1 - OPTIMALITY_RTOL):  # nothing beats the optimum
        return False
    if method == "h2":
        return h2 <= optimum * (1 + OPTIMALITY_RTOL)
    if method == "hinf":
        return hinf_norm(loop)[0] < hinf_norm(closed_loop(plant, riccati_gain))[0] * (1 - OPTIMALITY_RTOL)
    return True  # anisotropic: between the two; bound to its key (method, a) by the stored key


def _load(path: Path, plant: GeneralisedPlant, method: str, a: float, key: str) -> SynthesisResult | None:
    """The cached result, or None (synthesise again) if the file is missing, unreadable, written
    for another key, or not a certified ``method`` gain of this plant: never trusted blindly."""
    try:
        data = json.loads(path.read_text())
        if data.get("key") != key:
            return None
        result = SynthesisResult(
            method=data["method"], a=data["a"], Kx=np.array(data["Kx"], dtype=float),
            Kr=np.array(data["Kr"], dtype=float), gamma=data["gamma"], status=data["status"],
            iterations=data["iterations"], solve_s=data["solve_s"], wall_s=data["wall_s"],
            norms=data["norms"])
        if (result.method, result.a) != (method, a) or not certified(result, plant, method):
            return None
        return result
    except (OSError, ValueError, KeyError, TypeError, AttributeError, np.linalg.LinAlgError):
        return None  # missing, unreadable or not verifiable: synthesise again


def design(plant: GeneralisedPlant, method: str, a: float) -> SynthesisResult:
    """``synthesis.statefbk.design``, imported on first use: a cached gain needs no cvxpy."""
    from synthesis.statefbk import design as synthesise
    return synthesise(plant, method, a)


def cached_design(plant: GeneralisedPlant, method: str, a: float) -> SynthesisResult:
    """``synthesis.statefbk.design`` through the disk cache."""
    directory = cache_dir()
    key = _key(method, a, plant)
    path = directory / f"{method}-{key}.json" if directory else None
    if path is not None and path.is_file():
        result = _load(path, plant, method, a, key)
        if result is not None:
            return result
    result = design(plant, method, a)
    if path is not None:
        try:
            path.parent.mkdir(parents=True, exist_ok=True)
            # atomic: parallel runs never read a half-written file, a failure leaves no temporary
            write_text_atomically(path, json.dumps({"key": key, **result.as_dict()}))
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
