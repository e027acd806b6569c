"""A campaign summary as a terminal table and as a figure (metric against each grid axis per
controller with 95 % bands; the claims' holding fractions with their Wilson intervals)."""

from __future__ import annotations

from pathlib import Path
from typing import Any

HEADLINE = (("rms_position_error_m", "rms pos", 1e3, "mm"),
            ("rms_error_psi_rad", "rms psi", 1e3, "mrad"),
            ("rms_torque_Nm", "rms u", 1.0, "N m"),
            ("split_attenuation_ratio", "z/w", 1.0, "-"))  # the disturbance response's power gain


def _mean_ci(stats: dict[str, Any], scale: float) -> str:
    if stats is None or stats["mean"] is None:
        return "-"
    text = f"{stats['mean'] * scale:.4g}"
    if stats["ci95"] is not None and None not in stats["ci95"]:
        lo, hi = (v * scale for v in stats["ci95"])
        text += f" [{lo:.4g}, {hi:.4g}]"
    return text


def summary_table(summary: dict[str, Any]) -> str:
    """Per cell: each controller's runs and headline metrics (mean [95 % CI]); each claim's
    holding fraction [Wilson 95 % CI] over the seeds where it could be evaluated."""
    lines = [f"{summary['name']}: {summary['runs']} runs, {summary['seeds']} seeds"
             + (f" — {summary['description']}" if summary["description"] else "")]
    head = ["controller", "done/div/fail"] + [f"{label} [{unit}]" for _, label, _, unit in HEADLINE]
    for cell in summary["cells"]:
        lines += ["", f"cell {cell['index']}: {cell['label']}"]
        table = [head]
        for name, entry in cell["controllers"].items():
            table.append([name, f"{entry['n_completed']}/{entry['n_diverged']}/{entry['n_failed']}"]
                         + [_mean_ci(entry["metrics"].get(column), scale) for column, _, scale, _ in HEADLINE])
        widths = [max(len(row[i]) for row in table) for i in range(len(head))]
        lines += ["  " + "  ".join(v.ljust(w) for v, w in zip(row, widths)) for row in table]
        for claim, entry in cell["claims"].items():
            if entry["holds_fraction"] is None:
                lines.append(f"  claim {claim}: not evaluable in {entry['n_not_evaluable']} groups")
            else:
                lo, hi = entry["ci95"]
                lines.append(f"  claim {claim}: holds in {entry['holds_fraction']:.0%} "
                             f"[{lo:.0%}, {hi:.0%}] of {entry['n']}")
    return "\n".join(lines)


def _determines(summary: dict[str, Any], axis: str, other: str) -> bool:
    """Each value of ``axis`` comes with one value of ``other`` (zipped keys, varied together)."""
    seen: dict[str, str] = {}
    for cell in summary["cells"]:
        key, value = str(cell["values"][axis]), str(cell["values"][other])
        if seen.setdefault(key, value) != value:
            return False
    return True


def _numeric_axes(summary: dict[str, Any]) -> list[str]:
    """The numeric grid axes that vary, one of each set of zipped keys."""
    values = [c["values"] for c in summary["cells"]]
    axes: list[str] = []
    for a in summary["axes"]:
        if (all(isinstance(v[a], (int, float)) and not isinstance(v[a], bool) for v in values)
                and len({v[a] for v in values}) > 1
                and not any(_determines(summary, b, a) and _determines(summary, a, b) for b in axes)):
            axes.append(a)
    return axes


def draw_campaign(summary: dict[str, Any], path: Path) -> None:
    """The metric-against-axis panels (one row per numeric grid axis, one column per headline
    metric) and the claim-fraction chart, as one PNG."""
    import matplotlib
    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    axes_names = _numeric_axes(summary)
    rows = max(len(axes_names), 0) + 1
    fig, grid = plt.subplots(rows, len(HEADLINE), figsize=(4.2 * len(HEADLINE), 3.2 * rows),
                             squeeze=False)
    colours = plt.get_cmap("tab10")
    for r, axis in enumerate(axes_names):
        others = [a for a in summary["axes"] if a != axis and not _determines(summary, axis, a)]
        xs = [cell["values"][axis] for cell in summary["cells"]]
        log_x = min(xs) > 0 and max(xs) / min(xs) > 100
        lines: dict[tuple, list] = {}
        for cell in summary["cells"]:
            lines.setdefault(tuple(str(cell["values"][a]) for a in others), []).append(cell)
        for c, (column, label, scale, unit) in enumerate(HEADLINE):
            ax = grid[r][c]
            for i, name in enumerate(summary["controllers"]):
                for j, (rest, cells) in enumerate(sorted(lines.items())):
                    cells = sorted(cells, key=lambda cell: cell["values"][axis])
                    points = [(cell["values"][axis], cell["controllers"][name]["metrics"].get(column))
                              for cell in cells]
                    points = [(x, s) for x, s in points if s is not None and s["mean"] is not None]
                    if not points:
                        continue
                    x = [p[0] for p in points]
                    ax.plot(x, [p[1]["mean"] * scale for p in points], marker="o", color=colours(i),
                            linestyle=("-", "--", ":", "-.")[j % 4],
                            label=name + (f" ({', '.join(rest)})" if rest else ""))
                    band = [p for p in points if p[1]["ci95"] is not None and None not in p[1]["ci95"]]
                    if band:
                        ax.fill_between([p[0] for p in band], [p[1]["ci95"][0] * scale for p in band],
                                        [p[1]["ci95"][1] * scale for p in band], color=colours(i), alpha=0.2)
            ax.set_xlabel(axis + "".join(f" = {a}" for a in summary["axes"]
                                         if a != axis and a not in others))
            if log_x:
                ax.set_xscale("log")
            ax.set_ylabel(f"{label} [{unit}]")
            ax.grid(alpha=0.3)
        grid[r][0].legend(fontsize=7, loc="best")
    claims = [(f"c{cell['index']} {name}", entry) for cell in summary["cells"]
              for name, entry in cell["claims"].items() if entry["holds_fraction"] is not None]
    ax = grid[rows - 1][0]
    for other in grid[rows - 1][1:]:
        other.axis("off")
    if claims:
        y = range(len(claims))
        fractions = [e["holds_fraction"] for _, e in claims]
        ax.barh(list(y), fractions, color="#4477aa",
                xerr=[[max(0.0, f - e["ci95"][0]) for f, (_, e) in zip(fractions, claims)],  # rounding
                      [max(0.0, e["ci95"][1] - f) for f, (_, e) in zip(fractions, claims)]], capsize=3)
        ax.set_yticks(list(y), [label[:60] for label, _ in claims], fontsize=7)
        ax.set_xlim(0, 1)
        ax.set_xlabel("fraction of seeds where the claim holds (95 % Wilson CI)")
    else:
        ax.text(0.5, 0.5, "no claim could be evaluated", ha="center", va="center")
        ax.axis("off")
    fig.suptitle(f"{summary['name']}: {summary['runs']} runs, {summary['seeds']} seeds")
    fig.tight_layout()
    fig.savefig(path, dpi=110)
    plt.close(fig)
