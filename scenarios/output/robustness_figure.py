"""The robustness figure: the static designs' predicted closed-loop spectral radius against the
mismatch with the MuJoCo confirmations marked, and the predictive controllers' error and torque
against the platform mass ratio (matplotlib, optional)."""

from __future__ import annotations

from collections.abc import Sequence
from pathlib import Path

import numpy as np

from scenarios.output.figure import _pyplot

Curve = tuple[str, str, np.ndarray, dict[str, np.ndarray]]        # weights, key, values, radii per design
Marker = tuple[str, str, str, float, bool]                        # weights, key, design, value, completed
Sweep = tuple[str, str, str, np.ndarray, np.ndarray, np.ndarray, np.ndarray]
"""weights, controller, model, ratios, RMS position error [m], RMS torque [N m], completed."""

_COLOURS = {"h2": "tab:blue", "hinf": "tab:red", "anisotropic": "tab:green",
            "mpc": "tab:purple", "mpc-tuned": "tab:orange"}
_LABELS = {"platform": "platform mass / model's", "mass_scale": "mass_scale (every link)"}


def draw_robustness(path: Path, curves: Sequence[Curve], markers: Sequence[Marker],
                    sweeps: Sequence[Sweep]) -> None:
    plt = _pyplot()
    fig, axes = plt.subplots(2, 2, figsize=(11, 8))
    weights = sorted({c[0] for c in curves} | {s[0] for s in sweeps})
    styles = dict(zip(weights, ("-", "--", ":", "-.")))
    for ax, key in zip(axes[0], ("platform", "mass_scale")):
        for w, k, values, radii in curves:
            if k == key:
                for design, radius in radii.items():
                    ax.plot(values, radius, styles[w], color=_COLOURS[design], label=f"{design} ({w})")
        for _weights, k, design, value, completed in markers:
            if k == key:
                ax.plot(value, 1.0, "o" if completed else "x", color=_COLOURS[design], mfc="none", ms=8)
        ax.axhline(1.0, color="black", lw=0.8)
        ax.axvline(1.0, color="grey", lw=0.5)
        ax.set_xscale("log")
        ax.set_xlabel(_LABELS[key])
        ax.set_ylabel("spectral radius of A + B Kx")
        ax.set_title(f"static gains vs {key} (o completed, x diverged in MuJoCo)", fontsize=9)
    axes[0][0].legend(fontsize=7)
    for ax, column, label, factor in ((axes[1][0], 4, "RMS position error [mm]", 1e3),
                                      (axes[1][1], 5, "RMS torque [N m]", 1.0)):
        for sweep in sweeps:
            w, controller, model, ratios, completed = sweep[0], sweep[1], sweep[2], sweep[3], sweep[6]
            values = np.where(completed, sweep[column], np.nan) * factor
            ax.plot(ratios, values, styles[w], marker="o" if model == "sdc" else "s", ms=3,
                    color=_COLOURS[controller], alpha=1.0 if model == "sdc" else 0.6,
                    label=f"{controller} {model} ({w})")
        ax.axvline(1.0, color="grey", lw=0.5)
        ax.set_xscale("log")
        ax.set_yscale("log")
        ax.set_xlabel(_LABELS["platform"])
        ax.set_ylabel(label)
        ax.set_title("predictive controllers (gaps: the run diverged)", fontsize=9)
    axes[1][0].legend(fontsize=6, ncol=2)
    fig.tight_layout()
    fig.savefig(path, dpi=110)
    plt.close(fig)
