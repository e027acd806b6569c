"""The paper's claims as computed metrics: each has a stable id, numbers, and a verdict that
is True / False, or None with a reason when the run cannot decide it; the ones that follow
from the physics of our reproduction are asserted, the rest are reported either way."""

from __future__ import annotations

import dataclasses
import math

import numpy as np

from scenarios.evaluation.claims import evaluate
from scenarios.evaluation.metrics import OSCILLATION_HZ, oscillation
from scenarios.evaluation.split import NO_SPLIT


def _claims(outcomes, baseline=None, scenario=None):
    metrics = {n: o.metrics for n, o in outcomes.items()}
    logs = {n: o.log for n, o in outcomes.items()}
    base = None if baseline is None else {n: o.metrics for n, o in baseline.items()}
    return {c["id"]: c for c in evaluate(metrics, logs, base, "paper-identical", scenario, 20_000)}


def test_claims_are_evaluated_with_evidence(identical, best):
    claims = _claims(best[1], identical[1], best[0])
    assert list(claims) == ["anisotropic-between", "mpc-transitions", "mpc-burst-torques",
                            "tuning-trades-accuracy", "tuning-follows-noise", "best-settings"]
    for claim in claims.values():
        assert isinstance(claim["holds"], bool) and any(ch.isdigit() for ch in claim["evidence"])
        assert claim["numbers"]
    transitions = claims["mpc-transitions"]["numbers"]
    assert transitions["kept"] + transitions["excluded"] == 3 and transitions["excluded"] == 2


def test_claims_without_bursts_or_twin_are_null_with_a_reason(identical):
    _, outcomes = identical
    metrics = {n: dataclasses.replace(o.metrics, split=NO_SPLIT) for n, o in outcomes.items()}
    claims = {c["id"]: c for c in evaluate(metrics, {n: o.log for n, o in outcomes.items()})}
    assert claims["anisotropic-between"]["holds"] is None and "twin" in claims["anisotropic-between"]["reason"]


def test_tuned_weight_follows_the_noise(identical):
    _, outcomes = identical
    log = outcomes["mpc-tuned"].log
    q = log.extras["q_y_x"]
    assert q.min() >= 0.005 - 1e-12 and q.max() <= 0.1 + 1e-12
    claim = _claims(outcomes)["tuning-follows-noise"]
    assert claim["holds"], claim["evidence"]


def test_tuning_suppresses_sharp_torques(identical):
    _, outcomes = identical
    assert outcomes["mpc-tuned"].metrics.burst_rms_torque_rate < 0.5 * outcomes["mpc"].metrics.burst_rms_torque_rate


def test_max_position_error_is_the_largest_planar_error(identical):
    for outcome in identical[1].values():
        e = outcome.log.error
        assert outcome.metrics.max_position_error == np.hypot(e[:, 0], e[:, 1]).max()
        assert outcome.metrics.max_position_error >= max(outcome.metrics.max_error["x"], outcome.metrics.max_error["y"])


def test_oscillation_is_the_torque_content_above_its_frequency():
    Ts, t = 0.01, np.arange(400) * 0.01
    fast = np.column_stack([np.sin(2 * np.pi * 20.0 * t)] * 4)     # 20 Hz: all of it above 10 Hz
    slow = np.column_stack([np.sin(2 * np.pi * 2.0 * t) + 0.3 * t] * 4)
    every = np.ones(t.size, dtype=bool)
    assert OSCILLATION_HZ == 10.0
    assert abs(oscillation(fast, every, Ts) - 1 / math.sqrt(2)) < 1e-3
    assert oscillation(slow, every, Ts) < 0.02 * 0.7   # leakage of the detrended 2 Hz wave only
    assert math.isnan(oscillation(fast, np.zeros(t.size, dtype=bool), Ts))
