"""The paper's claims (section V-B, Fig. 3, conclusion) and the designs' own promises, each a
metric that can fail.

Every check returns ``{"id", "claim", "holds", "evidence", "numbers"}``: a stable id, the
prose, ``True`` / ``False``, or ``None`` with a ``reason`` when the run cannot decide it (no
bursts, no windows, no twin), the evidence in words and the deciding numbers (SI units).
"""

from __future__ import annotations

import math

import numpy as np

from scenarios.definition.disturbances import in_windows
from scenarios.definition.settings import Scenario
from scenarios.evaluation.linear import linear_comparison, norm_curves, shared_weights
from scenarios.evaluation.metrics import RunMetrics
from scenarios.simulation.runlog import RunLog

STATIC = ("h2", "hinf", "anisotropic")
Claim = dict[str, object]
NO_TRANSIENT = 0.05   # a transient below 5 % of the steady lag is "none to speak of"
FLIP_LEVELS = np.array([0.0, 0.01, 0.03, 0.1, 0.25, 0.5, 1.0, 2.0, 4.0, 8.0, 16.0, 32.0])


def _claim(id_: str, text: str, holds: bool | None, evidence: str, numbers: dict,
           reason: str = "") -> Claim:
    claim = {"id": id_, "claim": text, "holds": None if holds is None else bool(holds),
             "evidence": evidence, "numbers": numbers}
    if holds is None:
        claim["reason"] = reason
    return claim


def _undecided(id_: str, text: str, reason: str) -> Claim:
    return _claim(id_, text, None, reason, {}, reason)


def _mm(value: float) -> str:
    return f"{value * 1e3:.4g} mm"


def _has_split(m: dict[str, RunMetrics], names) -> bool:
    return all(not math.isnan(m[n].split.disturbance_rms_position) for n in names)


def anisotropic_between(m: dict[str, RunMetrics]) -> Claim:
    """Fig. 3 left / conclusion: the anisotropic design lies between H2 and H-infinity, in the
    disturbance response (run minus its noise-free twin), not the lag."""
    text = "anisotropic control behaves between H2 and H-infinity (disturbance response)"
    if not _has_split(m, STATIC):
        return _undecided("anisotropic-between", text, "no error split (twin off or no disturbance)")
    parts, holds, numbers = [], True, {}
    for label, key, fmt in (("RMS position response", "disturbance_rms_position", _mm),
                            ("RMS torque response", "disturbance_rms_torque", lambda v: f"{v:.4g} N m")):
        h2, hinf, an = (getattr(m[name].split, key) for name in STATIC)
        inside = min(h2, hinf) <= an <= max(h2, hinf)
        holds &= inside
        numbers[key] = {"h2": h2, "anisotropic": an, "hinf": hinf}
        parts.append(f"{label}: H2 {fmt(h2)}, anisotropic {fmt(an)}, H-inf {fmt(hinf)} "
                     f"({'between' if inside else 'outside'})")
    return _claim("anisotropic-between", text, holds, "; ".join(parts), numbers)


def mpc_better_at_transitions(m: dict[str, RunMetrics]) -> Claim:
    """V-B: MPC tracks well where the trajectory's shape changes: its transient at the segment
    changes (error within +-0.25 s minus the steady lag of the segments) is the smallest."""
    text = "MPC tracks better than the static gains around segment changes"
    t = {name: m[name].transients for name in ("mpc", *STATIC)}
    kept, excluded = t["mpc"].kept, t["mpc"].excluded
    if kept == 0:
        return _undecided("mpc-transitions", text,
                          f"no segment change outside the bursts ({excluded} of {excluded} windows overlap one)")
    excess = {name: v.excess for name, v in t.items()}
    steady = {name: v.steady for name, v in t.items()}
    best = min(STATIC, key=excess.get)
    none = max(abs(v) for v in excess.values()) < NO_TRANSIENT * min(steady.values())
    evidence = (f"transient (RMS within +-0.25 s minus the steady lag) over {kept} change(s), "
                f"{excluded} excluded for overlapping a burst: "
                + ", ".join(f"{n} {_mm(excess[n])} (lag {_mm(steady[n])})" for n in excess))
    if none:
        evidence += f"; the S shows no transient to speak of (every one < {NO_TRANSIENT:.0%} of the lag)"
    return _claim("mpc-transitions", text, excess["mpc"] < excess[best], evidence,
                  {"excess": excess, "steady_lag": steady, "kept": kept, "excluded": excluded,
                   "no_transient": none})


def mpc_torques_at_bursts(m: dict[str, RunMetrics]) -> Claim:
    """V-B: at noise bursts MPC raises and oscillates its torques; static gains stay smooth.
    Raise: RMS torque rate in the bursts; oscillation: RMS torque content above 10 Hz in the
    bursts (metrics.oscillation); MPC must exceed every static gain in both."""
    text = "at noise bursts MPC raises and oscillates its torques while the static gains stay smooth"
    if math.isnan(m["mpc"].burst_rms_torque_rate):
        return _undecided("mpc-burst-torques", text, "the run has no noise bursts")
    rate = {n: m[n].burst_rms_torque_rate for n in ("mpc", *STATIC)}
    wobble = {n: m[n].burst_oscillation for n in ("mpc", *STATIC)}
    holds = rate["mpc"] > max(rate[n] for n in STATIC) and wobble["mpc"] > max(wobble[n] for n in STATIC)
    return _claim(
        "mpc-burst-torques", text, holds,
        "in bursts, RMS torque rate: " + ", ".join(f"{n} {v:.4g}" for n, v in rate.items())
        + " N m/s; RMS torque above 10 Hz: " + ", ".join(f"{n} {v:.4g}" for n, v in wobble.items()) + " N m",
        {"burst_rms_torque_rate": rate, "burst_oscillation": wobble})


def tuning_trades_accuracy(m: dict[str, RunMetrics]) -> Claim:
    """V-B: online tuning suppresses sharp torques at the cost of accuracy."""
    text = "online tuning of Qy suppresses sharp torques at the cost of accuracy"
    mpc, tuned = m["mpc"], m["mpc-tuned"]
    if math.isnan(mpc.burst_rms_torque_rate):
        return _undecided("tuning-trades-accuracy", text, "the run has no noise bursts")
    holds = (tuned.burst_rms_torque_rate < mpc.burst_rms_torque_rate
             and tuned.rms_position_error > mpc.rms_position_error)
    return _claim(
        "tuning-trades-accuracy", text, holds,
        f"RMS torque rate in bursts: tuned {tuned.burst_rms_torque_rate:.4g} vs MPC "
        f"{mpc.burst_rms_torque_rate:.4g} N m/s; RMS position error: tuned "
        f"{_mm(tuned.rms_position_error)} vs MPC {_mm(mpc.rms_position_error)}",
        {"burst_rms_torque_rate": {"mpc-tuned": tuned.burst_rms_torque_rate, "mpc": mpc.burst_rms_torque_rate},
         "rms_position_error": {"mpc-tuned": tuned.rms_position_error, "mpc": mpc.rms_position_error}})


def tuning_follows_noise(log: RunLog) -> Claim:
    """III-C / V-B: when the noise grows, Q_y is decreased, and vice versa."""
    text = "the tuned Qy is lowered while the noise is amplified"
    burst = in_windows(log.t, log.noise_windows)
    if not burst.any() or burst.all():
        return _undecided("tuning-follows-noise", text, "the run has no noise bursts")
    q = np.column_stack([v for k, v in sorted(log.extras.items()) if k.startswith("q_y_")])
    inside, outside = float(np.mean(q[burst])), float(np.mean(q[~burst]))
    return _claim("tuning-follows-noise", text, inside < outside,
                  f"mean q_y in bursts {inside:.4g}, outside {outside:.4g}",
                  {"burst_mean_q_y": inside, "quiet_mean_q_y": outside})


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
        "best-settings", f"the 'best' settings reduce the tracking error against {baseline_name}",
        holds, "RMS position error best vs baseline: "
        + ", ".join(f"{n} {_mm(b)} vs {_mm(a)}" for n, (b, a) in pairs.items()),
        {"rms_position_error": {n: {"best": b, "baseline": a} for n, (b, a) in pairs.items()}})


def attenuates_best(m: dict[str, RunMetrics], scenario: Scenario, design: str, spec: str,
                    id_: str, text: str, linear_samples: int) -> Claim:
    """``design`` has the smallest attenuation ratio of the three static designs under the
    scenario's process disturbance, on MuJoCo (RMS z_d / RMS w of the split) and on the linear
    plant (power gain of synthesis.attenuation under ``spec``)."""
    if not _has_split(m, STATIC):
        return _undecided(id_, text, "no error split (twin off)")
    if shared_weights(scenario) is None:
        return _undecided(id_, text, "the three designs have different weights: no common plant")
    robot = {n: m[n].split.attenuation_ratio for n in STATIC}
    linear = linear_comparison(scenario, spec, linear_samples).designs
    gains = {n: linear[n].power_gain for n in STATIC}
    holds = min(robot, key=robot.get) == design and min(gains, key=gains.get) == design
    return _claim(
        id_, text, holds,
        "attenuation RMS z_d / RMS w on MuJoCo: " + ", ".join(f"{n} {v:.4g}" for n, v in robot.items())
        + f"; linear power gain ({spec}, {linear_samples:.0e} samples): "
        + ", ".join(f"{n} {v:.4g} [{linear[n].power_gain_ci95[0]:.4g}, {linear[n].power_gain_ci95[1]:.4g}]"
                    for n, v in gains.items()),
        {"mujoco_attenuation_ratio": robot, "linear_power_gain": gains,
         "linear_power_gain_ci95": {n: list(linear[n].power_gain_ci95) for n in STATIC}})


def ordering_flips(scenario: Scenario) -> Claim:
    """The best design moves from H2 (white, a = 0) to H-infinity (large a): ||T_D||_a of the
    three loops over the level a (exact, the Riccati method)."""
    text = "the best attenuating design flips from H2 at a = 0 to H-infinity as a grows"
    curves = norm_curves(scenario, FLIP_LEVELS)
    best = [min(STATIC, key=lambda n: curves[n][i]) for i in range(FLIP_LEVELS.size)]
    changes = [f"{best[i - 1]} -> {best[i]} between a = {FLIP_LEVELS[i - 1]:g} and {FLIP_LEVELS[i]:g}"
               for i in range(1, len(best)) if best[i] != best[i - 1]]
    holds = best[0] == "h2" and best[-1] == "hinf"
    return _claim("ordering-flip", text, holds,
                  f"smallest ||T||_a: {best[0]} at a = 0, {best[-1]} at a = {FLIP_LEVELS[-1]:g}; "
                  + ("; ".join(changes) or "no change"),
                  {"levels": FLIP_LEVELS.tolist(), "anisotropic_norm": {n: c.tolist() for n, c in curves.items()},
                   "best": best})


def design_claims(m: dict[str, RunMetrics], scenario: Scenario, linear_samples: int) -> list[Claim]:
    """The designs' own promises, where the scenario's process disturbance tests one."""
    process = scenario.disturbance.process
    if not process.active or process.kind == "anisotropic":
        return []
    if process.kind == "white":
        return [attenuates_best(m, scenario, "h2", "white", "h2-white-best",
                                "H2 attenuates white process noise best", linear_samples)]
    spec = f"worst-case:{process.design}"
    claims = [attenuates_best(m, scenario, process.design, spec, f"{process.design}-worst-case-best",
                              f"the {process.design} design attenuates its own worst-case "
                              f"a = {process.a:g} disturbance best", linear_samples)]
    if process.a != scenario.controllers.anisotropic.a:
        claims[0] = _undecided(claims[0]["id"], claims[0]["claim"],
                               f"the worst case is at a = {process.a:g}, the linear comparison at the "
                               f"design level {scenario.controllers.anisotropic.a:g}")
    return claims + [ordering_flips(scenario)]


def evaluate(metrics: dict[str, RunMetrics], logs: dict[str, RunLog],
             baseline: dict[str, RunMetrics] | None = None, baseline_name: str = "",
             scenario: Scenario | None = None, linear_samples: int = 200_000) -> list[Claim]:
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
    if scenario is not None and set(STATIC) <= done:
        claims += design_claims(metrics, scenario, linear_samples)
    return claims
