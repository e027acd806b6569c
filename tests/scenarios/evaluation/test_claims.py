"""The paper's claims as computed metrics: each has numbers, and the ones that follow from
the physics of our reproduction are asserted; the rest are reported either way."""

from __future__ import annotations

from scenarios.evaluation.claims import evaluate


def _claims(outcomes, baseline=None):
    metrics = {n: o.metrics for n, o in outcomes.items()}
    logs = {n: o.log for n, o in outcomes.items()}
    base = None if baseline is None else {n: o.metrics for n, o in baseline.items()}
    return {c["claim"]: c for c in evaluate(metrics, logs, base, "paper-identical")}


def test_claims_are_evaluated_with_evidence(identical, best):
    claims = _claims(best[1], identical[1])
    assert len(claims) == 6
    for claim in claims.values():
        assert isinstance(claim["holds"], bool) and any(ch.isdigit() for ch in claim["evidence"])


def test_tuned_weight_follows_the_noise(identical):
    _, outcomes = identical
    log = outcomes["mpc-tuned"].log
    q = log.extras["q_y_x"]
    assert q.min() >= 0.005 - 1e-12 and q.max() <= 0.1 + 1e-12
    claim = _claims(outcomes)["the tuned Qy is lowered while the noise is amplified"]
    assert claim["holds"], claim["evidence"]


def test_tuning_suppresses_sharp_torques(identical):
    _, outcomes = identical
    assert outcomes["mpc-tuned"].metrics.burst_rms_torque_rate < 0.5 * outcomes["mpc"].metrics.burst_rms_torque_rate
