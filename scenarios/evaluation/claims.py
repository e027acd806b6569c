"""The paper's claims (section V-B, Fig. 3, conclusion), each a metric that can fail.

Every check returns ``{"claim", "holds", "evidence"}`` with the numbers it compared; a claim
that does not reproduce is reported as such.
"""

from __future__ import annotations

import numpy as np

from scenarios.definition.disturbances import in_windows
from scenarios.evaluation.metrics import RunMetrics
from scenarios.simulation.runlog import RunLog

STATIC = ("h2", "hinf", "anisotropic")
Claim = dict[str, object]


def _claim(text: str, holds: bool, evidence: str) -> Claim:
    return {"claim": text, "holds": bool(holds), "evidence": evidence}


def _mm(value: float) -> str:
    return f"{value * 1e3:.4g} mm"


def anisotropic_between(m: dict[str, RunMetrics]) -> Claim:
    """Fig. 3 left / conclusion: the anisotropic design lies between H2 and H-infinity."""
    parts, holds = [], True
    for label, key, fmt in (("RMS position error", "rms_position_error", _mm),
                            ("RMS torque", "rms_torque", lambda v: f"{v:.4g} N m")):
        h2, hinf, an = (getattr(m[name], key) for name in STATIC)
        inside = min(h2, hinf) <= an <= max(h2, hinf)
        holds &= inside
        parts.append(f"{label}: H2 {fmt(h2)}, anisotropic {fmt(an)}, H-inf {fmt(hinf)} "
                     f"({'between' if inside else 'outside'})")
    return _claim("anisotropic control behaves between H2 and H-infinity", holds, "; ".join(parts))


def mpc_better_at_transitions(m: dict[str, RunMetrics]) -> Claim:
    """V-B: MPC tracks well where the trajectory's shape changes (segment transitions)."""
    mpc = m["mpc"].transition_rms_position_error
    static = {name: m[name].transition_rms_position_error for name in STATIC}
    best = min(static, key=static.get)
    return _claim(
        "MPC tracks better than the static gains around segment changes",
        mpc < static[best],
        f"RMS position error within +-0.25 s of segment changes: MPC {_mm(mpc)}; "
        + ", ".join(f"{n} {_mm(v)}" for n, v in static.items()),
    )


def mpc_torques_at_bursts(m: dict[str, RunMetrics]) -> Claim:
    """V-B: at noise bursts MPC raises and oscillates its torques; static gains stay smooth."""
    mpc = m["mpc"]
    ratio = mpc.burst_rms_torque_rate / mpc.quiet_rms_torque_rate
    static = {name: m[name].burst_rms_torque_rate for name in STATIC}
    holds = ratio > 1.0 and mpc.burst_rms_torque_rate > max(static.values())
    return _claim(
        "at noise bursts MPC raises and oscillates its torques while the static gains stay smooth",
        holds,
        f"RMS torque rate in bursts / outside: MPC {mpc.burst_rms_torque_rate:.4g} / "
        f"{mpc.quiet_rms_torque_rate:.4g} N m/s (x{ratio:.3g}); static in bursts: "
        + ", ".join(f"{n} {v:.4g}" for n, v in static.items()) + " N m/s",
    )


def tuning_trades_accuracy(m: dict[str, RunMetrics]) -> Claim:
    """V-B: online tuning suppresses sharp torques at the cost of accuracy."""
    mpc, tuned = m["mpc"], m["mpc-tuned"]
    holds = (tuned.burst_rms_torque_rate < mpc.burst_rms_torque_rate
             and tuned.rms_position_error > mpc.rms_position_error)
    return _claim(
        "online tuning of Qy suppresses sharp torques at the cost of accuracy",
        holds,
        f"RMS torque rate in bursts: tuned {tuned.burst_rms_torque_rate:.4g} vs MPC "
        f"{mpc.burst_rms_torque_rate:.4g} N m/s; RMS position error: tuned "
        f"{_mm(tuned.rms_position_error)} vs MPC {_mm(mpc.rms_position_error)}",
    )


def tuning_follows_noise(log: RunLog) -> Claim:
    """III-C / V-B: when the noise grows, Q_y is decreased, and vice versa."""
    q = np.column_stack([v for k, v in sorted(log.extras.items()) if k.startswith("q_y_")])
    burst = in_windows(log.t, log.noise_windows)
    text = "the tuned Qy is lowered while the noise is amplified"
    if not burst.any() or burst.all():  # a mean of nothing would be a RuntimeWarning and nan
        return _claim(text, False, "not evaluable: no step inside and outside a noise window")
    inside, outside = float(np.mean(q[burst])), float(np.mean(q[~burst]))
    return _claim(text, inside < outside,
                  f"mean q_y in bursts {inside:.4g}, outside {outside:.4g}")


def best_settings_reduce_error(best: dict[str, RunMetrics], baseline: dict[str, RunMetrics],
                               baseline_name: str) -> Claim:
    """V-B: the individual ('best') settings reduce the tracking error."""
    pairs = {name: (best[name].rms_position_error, baseline[name].rms_position_error)
             for name in best if name in baseline}
    # the tuned MPC is the 'best' MPC; compare it with the baseline's (untuned) MPC
    if "mpc-tuned" in best and "mpc" in baseline:
        pairs["mpc-tuned"] = (best["mpc-tuned"].rms_position_error, baseline["mpc"].rms_position_error)
    holds = all(b < a for b, a in pairs.values())
    return _claim(
        f"the 'best' settings reduce the tracking error against {baseline_name}",
        holds,
        "RMS position error best vs baseline: "
        + ", ".join(f"{n} {_mm(b)} vs {_mm(a)}" for n, (b, a) in pairs.items()),
    )


def evaluate(metrics: dict[str, RunMetrics], logs: dict[str, RunLog],
             baseline: dict[str, RunMetrics] | None = None, baseline_name: str = "") -> list[Claim]:
    """Every claim whose controllers completed in this comparison."""
    done = {name for name, m in metrics.items() if m.status == "completed"}
    claims = []
    if set(STATIC) <= done:
        claims.append(anisotropic_between(metrics))
    if {"mpc", *STATIC} <= done:
        claims += [mpc_better_at_transitions(metrics), mpc_torques_at_bursts(metrics)]
    if {"mpc", "mpc-tuned"} <= done:
        claims.append(tuning_trades_accuracy(metrics))
    if "mpc-tuned" in done:
        claims.append(tuning_follows_noise(logs["mpc-tuned"]))
    if baseline is not None:
        claims.append(best_settings_reduce_error(
            {n: m for n, m in metrics.items() if n in done},
            {n: m for n, m in baseline.items() if m.status == "completed"}, baseline_name))
    return claims
