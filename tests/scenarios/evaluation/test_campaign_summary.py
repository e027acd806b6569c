"""Campaign statistics against independent formulas, and metric columns that carry units."""

from __future__ import annotations

import dataclasses
import math

import numpy as np
import pytest
from scipy import stats

from scenarios.evaluation.campaign_summary import summarise, t_interval, wilson_interval
from scenarios.evaluation.columns import claim_id, flatten, metric_columns, unflatten, unlabelled_fields
from scenarios.evaluation.metrics import RunMetrics, Transients
from scenarios.evaluation.split import ErrorSplit


def metrics(seed: int, scale: float = 1.0, status: str = "completed") -> RunMetrics:
    rng = np.random.default_rng(seed)
    values = {}
    for f in dataclasses.fields(RunMetrics):
        if f.name == "status":
            values[f.name] = status
        elif f.name == "steps":
            values[f.name] = 901
        elif f.name in ("rms_error", "max_error"):
            values[f.name] = {a: float(rng.uniform(1e-4, 1e-3)) * scale for a in ("x", "y", "psi")}
        elif f.name == "transients":
            values[f.name] = Transients(*(float(rng.uniform(1e-4, 1e-3)) * scale for _ in range(2)), 2, 1)
        elif f.name == "split":
            values[f.name] = ErrorSplit(*(float(rng.uniform(0.1, 1.0)) * scale for _ in range(8)), "process",
                                        float(rng.uniform(1e-5, 1e-4)))
        else:
            values[f.name] = float(rng.uniform(0.1, 1.0)) * scale
    return RunMetrics(**values)


def test_every_metric_has_a_unit_and_columns_round_trip() -> None:
    assert unlabelled_fields() == []
    m = metrics(3)
    row = flatten(m)
    assert list(row) == metric_columns()
    assert {"rms_error_x_m", "rms_error_psi_rad", "rms_torque_Nm", "rms_torque_rate_Nm_per_s",
            "max_loop_violation_m", "wall_s"} <= set(row)
    assert unflatten(row) == m


def test_claim_ids_are_stable() -> None:
    assert claim_id({"id": "between", "claim": "x"}) == "between"
    assert claim_id({"claim": "MPC tracks better, around changes"}) == "mpc_tracks_better_around_changes"


def test_t_interval_matches_scipy() -> None:
    values = list(np.random.default_rng(0).normal(2.0, 0.3, 17))
    got = t_interval(values)
    lo, hi = stats.t.interval(0.95, len(values) - 1, loc=np.mean(values), scale=stats.sem(values))
    assert got["n"] == 17 and got["mean"] == pytest.approx(np.mean(values), rel=1e-14)
    assert got["std"] == pytest.approx(np.std(values, ddof=1), rel=1e-12)
    assert got["ci95"] == pytest.approx([lo, hi], rel=1e-12)
    assert t_interval([1.0])["ci95"] is None and t_interval([])["mean"] is None


@pytest.mark.parametrize("k, n", [(0, 10), (3, 10), (27, 30), (30, 30), (1, 1)])
def test_wilson_interval_solves_its_defining_quadratic(k: int, n: int) -> None:
    """The Wilson bounds are the roots p of (k/n - p)^2 = z^2 p (1 - p) / n."""
    z, phat = stats.norm.ppf(0.975), k / n
    roots = np.sort(np.roots([1 + z * z / n, -(2 * phat + z * z / n), phat * phat]).real)
    assert wilson_interval(k, n) == pytest.approx(tuple(np.clip(roots, 0, 1)), abs=1e-12)


def _rows(cell: int, scenario_scale: float) -> list[dict]:
    rows = []
    for seed in range(1, 7):
        key = f"g{cell}-{seed}"
        for name, scale in (("h2", 1.0), ("hinf", 0.5)):
            status = "diverged" if (name == "hinf" and seed == 6) else "completed"
            status_text = "completed" if status == "completed" else "diverged at t = 1 s: x"
            m = metrics(seed, scale * scenario_scale, status_text)
            rows.append({"cell": cell, "seed": seed, "controller": name, "group_key": key,
                         "status_code": status, **flatten(m),
                         "claim_between": None if seed == 1 else seed % 2 == 0})
    return rows


def test_summary_counts_intervals_pairs_and_the_baseline_pairing() -> None:
    manifest = {"name": "t", "description": "", "axes": ["scenario"], "controllers": ["h2", "hinf"],
                "seeds": list(range(1, 7)),
                "cells": [{"index": 0, "label": "base", "values": {"scenario": "base"},
                           "scenario": "base", "baseline": ""},
                          {"index": 1, "label": "best", "values": {"scenario": "best"},
                           "scenario": "best", "baseline": "base"}]}
    rows = _rows(0, 1.0) + _rows(1, 0.5)
    summary = summarise(rows, manifest)
    cell = summary["cells"][0]
    hinf = cell["controllers"]["hinf"]
    assert (hinf["n"], hinf["n_completed"], hinf["n_diverged"], hinf["n_failed"]) == (6, 5, 1, 0)
    done = [r["rms_torque_Nm"] for r in _rows(0, 1.0) if r["controller"] == "hinf" and r["seed"] != 6]
    assert hinf["metrics"]["rms_torque_Nm"]["mean"] == pytest.approx(np.mean(done), rel=1e-14)
    # claim: seeds 2..6, holds for even seeds -> 3 of 5; seed 1 not evaluable
    between = cell["claims"]["between"]
    assert (between["n"], between["n_not_evaluable"], between["holds_fraction"]) == (5, 1, 0.6)
    # paired h2 - hinf on the 5 seeds both completed: hinf is exactly half of h2
    pair = cell["paired"]["h2 - hinf"]["rms_torque_Nm"]
    h2 = {r["seed"]: r["rms_torque_Nm"] for r in _rows(0, 1.0) if r["controller"] == "h2"}
    assert pair["n"] == 5 and pair["mean"] == pytest.approx(np.mean([h2[s] / 2 for s in range(1, 6)]))
    assert pair["a_lower_fraction"] == 0.0
    # the 'best' cell halves every error of its baseline: the claim holds on every seed
    best = [v for k, v in summary["cells"][1]["claims"].items() if k == "best-settings"]
    assert len(best) == 1 and best[0]["holds_fraction"] == 1.0 and best[0]["n"] == 6
    assert all(math.isfinite(v) for v in best[0]["ci95"])
