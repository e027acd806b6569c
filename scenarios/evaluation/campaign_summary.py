"""A campaign's statistics: per cell and controller, each metric's mean, standard deviation and
95 % confidence interval; per cell, each claim's holding fraction with its Wilson interval;
paired differences between controllers on the same seeds (what decides "A better than B").

Metric intervals are Student-t intervals of the mean over the completed runs (a run that
diverged has no comparable metrics; it is counted in ``n_diverged``). A claim that could not
be evaluated in a group (``null``) is counted in ``n_not_evaluable`` and left out of the
fraction. Paired differences are ``A - B`` on the seeds where both completed, with a t
interval of the mean difference and the fraction of seeds where A is lower.

Examples
--------
>>> from scenarios.evaluation.campaign_summary import wilson_interval
>>> [round(v, 3) for v in wilson_interval(27, 30)]
[0.744, 0.965]
"""

from __future__ import annotations

import json
import math
import os
import uuid
from collections import defaultdict
from pathlib import Path
from typing import Any

from moving_slide.errors import BadInput
from scenarios.evaluation.claims import best_settings_reduce_error
from scenarios.evaluation.columns import claim_id, metric_columns, unflatten

Z95 = 1.959963984540054  # two-sided 95 % normal quantile
SUMMARY = "summary.json"
NOT_STATISTICS = ("steps", "status", "wall_s", "split_ratio_stream")  # labels and counts, not numbers to average


def _finite(value: float) -> float | None:
    return value if math.isfinite(value) else None


def t_interval(values: list[float]) -> dict[str, Any]:
    """n, mean, std (ddof 1) and the 95 % t interval of the mean (``None`` below n = 2)."""
    from scipy.stats import t

    n = len(values)
    if n == 0:
        return {"n": 0, "mean": None, "std": None, "ci95": None}
    mean = math.fsum(values) / n
    if n == 1:
        return {"n": 1, "mean": _finite(mean), "std": None, "ci95": None}
    std = math.sqrt(math.fsum((v - mean) ** 2 for v in values) / (n - 1))
    half = float(t.ppf(0.975, n - 1)) * std / math.sqrt(n)
    return {"n": n, "mean": _finite(mean), "std": _finite(std),
            "ci95": [_finite(mean - half), _finite(mean + half)]}


def wilson_interval(successes: int, n: int) -> tuple[float, float]:
    """The 95 % Wilson score interval of a binomial proportion."""
    if n == 0:
        return (0.0, 1.0)
    p = successes / n
    centre = (p + Z95 ** 2 / (2 * n)) / (1 + Z95 ** 2 / n)
    half = Z95 * math.sqrt(p * (1 - p) / n + Z95 ** 2 / (4 * n * n)) / (1 + Z95 ** 2 / n)
    return (max(0.0, centre - half), min(1.0, centre + half))


def _fraction(verdicts: list[bool | None]) -> dict[str, Any]:
    known = [v for v in verdicts if v is not None]
    holds = sum(bool(v) for v in known)
    return {"n": len(known), "n_not_evaluable": len(verdicts) - len(known),
            "holds_fraction": holds / len(known) if known else None,
            "ci95": list(wilson_interval(holds, len(known))) if known else None}


def _statistics_columns() -> list[str]:
    return [c for c in metric_columns() if c not in NOT_STATISTICS]


def summarise(rows: list[dict[str, Any]], manifest: dict[str, Any]) -> dict[str, Any]:
    """The summary document of a campaign's rows (as :func:`pyarrow.Table.to_pylist` gives)."""
    controllers = manifest["controllers"]
    columns = [c for c in _statistics_columns() if not any(isinstance(r.get(c), str) for r in rows)]
    by_cell: dict[int, list[dict]] = defaultdict(list)
    for row in rows:
        by_cell[row["cell"]].append(row)
    cells = []
    for cell in manifest["cells"]:
        cell_rows = by_cell.get(cell["index"], [])
        cells.append({"index": cell["index"], "label": cell["label"], "values": cell["values"],
                      "controllers": {name: _controller(cell_rows, name, columns) for name in controllers},
                      "claims": _claims(cell_rows),
                      "paired": _paired(cell_rows, controllers, columns)})
    _baseline_claims(cells, by_cell, manifest)
    return {"name": manifest["name"], "description": manifest["description"],
            "axes": manifest["axes"], "controllers": controllers, "seeds": len(manifest["seeds"]),
            "runs": len(rows), "cells": cells}


def _controller(rows: list[dict], name: str, columns: list[str]) -> dict[str, Any]:
    mine = [r for r in rows if r["controller"] == name]
    done = [r for r in mine if r["status_code"] == "completed"]
    return {"n": len(mine), "n_completed": len(done),
            "n_diverged": sum(r["status_code"] == "diverged" for r in mine),
            "n_failed": sum(r["status_code"] == "failed" for r in mine),
            "metrics": {c: t_interval([r[c] for r in done if _number(r.get(c))]) for c in columns}}


def _number(value: Any) -> bool:
    """A finite number (not a label such as the split's stream name, not a bool)."""
    return isinstance(value, (int, float)) and not isinstance(value, bool) and math.isfinite(value)


def _claims(rows: list[dict]) -> dict[str, Any]:
    groups: dict[str, dict] = {}
    for row in rows:  # every row of a group carries the group's claims
        groups.setdefault(row["group_key"], row)
    names = sorted({k for row in groups.values() for k in row if k.startswith("claim_")})
    return {name.removeprefix("claim_"): _fraction([g.get(name) for g in groups.values()])
            for name in names}


def _paired(rows: list[dict], controllers: list[str], columns: list[str]) -> dict[str, Any]:
    by_seed = {(r["controller"], r["seed"]): r for r in rows if r["status_code"] == "completed"}
    seeds = sorted({r["seed"] for r in rows})
    pairs = {}
    for i, a in enumerate(controllers):
        for b in controllers[i + 1:]:
            common = [s for s in seeds if (a, s) in by_seed and (b, s) in by_seed]
            entry = {}
            for column in columns:
                diffs = [by_seed[(a, s)][column] - by_seed[(b, s)][column] for s in common
                         if _number(by_seed[(a, s)].get(column)) and _number(by_seed[(b, s)].get(column))]
                stats = t_interval(diffs)
                stats["a_lower_fraction"] = (sum(d < 0 for d in diffs) / len(diffs)) if diffs else None
                entry[column] = stats
            pairs[f"{a} - {b}"] = entry
    return pairs


def _baseline_claims(cells: list[dict], by_cell: dict[int, list[dict]], manifest: dict) -> None:
    """'The best settings reduce the error' for each cell whose scenario's baseline is another
    cell of the campaign with the same other axis values, paired by seed (so a campaign that
    holds both runs the baseline once)."""
    info = {c["index"]: c for c in manifest["cells"]}
    for cell in cells:
        own = info[cell["index"]]
        if not own["baseline"]:
            continue
        others = {k: v for k, v in own["values"].items() if k != "scenario"}
        match = [c for c in manifest["cells"] if c["scenario"] == own["baseline"]
                 and {k: v for k, v in c["values"].items() if k != "scenario"} == others]
        if not match:
            continue
        best, base = _metrics_by_seed(by_cell[cell["index"]]), _metrics_by_seed(by_cell[match[0]["index"]])
        verdicts: list[bool | None] = []
        for seed in sorted(set(best) & set(base)):
            if best[seed] and base[seed]:
                verdicts.append(best_settings_reduce_error(best[seed], base[seed], own["baseline"])["holds"])
            else:
                verdicts.append(None)
        name = claim_id(best_settings_reduce_error({}, {}, own["baseline"]))
        cell["claims"][name] = _fraction(verdicts)


def _metrics_by_seed(rows: list[dict]) -> dict[int, dict]:
    out: dict[int, dict] = defaultdict(dict)
    for r in rows:
        out.setdefault(r["seed"], {})
        if r["status_code"] == "completed":
            out[r["seed"]][r["controller"]] = unflatten(r)
    return out


def read_rows(folder: Path) -> tuple[list[dict[str, Any]], dict[str, Any]]:
    """The rows of ``runs.parquet`` and the campaign's manifest, from a results folder."""
    import pyarrow.parquet as pq

    manifest_path, runs = folder / "campaign.json", folder / "runs.parquet"
    if not manifest_path.is_file():
        raise BadInput(f"{str(folder)!r} holds no campaign (no campaign.json)")
    manifest = json.loads(manifest_path.read_text())
    rows = pq.read_table(runs).to_pylist() if runs.is_file() else []
    return rows, manifest


def write_summary(folder: Path) -> dict[str, Any]:
    """Summarise the folder's runs into ``summary.json`` (written whole or not at all)."""
    rows, manifest = read_rows(folder)
    summary = summarise(rows, manifest)
    temporary = folder / f".{SUMMARY}.{uuid.uuid4().hex}.tmp"
    temporary.write_text(json.dumps(summary, indent=1, allow_nan=False))
    os.replace(temporary, folder / SUMMARY)
    return summary
