"""A Fig.-3-style figure of a comparison: errors of x, y, psi and each controller's torques
over time, the noise windows shaded and the segment changes marked (matplotlib, optional).

Colours are Okabe & Ito's colour-blind-safe palette: the controllers take five of its
colours, the drives u1-u4 the others (black, blue, grey, yellow-brown) with a line style each,
so no colour means both a controller and a drive. Lines that overlap stay visible: each
controller has its own dash pattern, and the lines are drawn widest first, half transparent.
The title states the settings the runs were made with (:func:`title_settings`).
"""

from __future__ import annotations

import os
import shutil
from pathlib import Path

from moving_slide.errors import BadInput
from scenarios.definition.files import check_path_encodable, write_atomically
from scenarios.definition.settings import Scenario
from scenarios.output.run_settings import title_settings
from scenarios.simulation.runlog import RunLog

CONTROLLER_COLOURS = ("#E69F00", "#56B4E9", "#009E73", "#D55E00", "#CC79A7")  # Okabe-Ito
CONTROLLER_DASHES = ((), (6, 2), (3, 1.5), (8, 2, 2, 2), (1.5, 1.5))
DRIVE_COLOURS = ("#000000", "#0072B2", "#7F7F7F", "#B8A700")  # Okabe-Ito black, blue; grey; dark yellow
DRIVE_STYLES = ("-", "--", "-.", ":")


def _pyplot():
    try:
        import matplotlib
    except ImportError:
        raise BadInput("the figure needs matplotlib: pip install 'moving-slide[figure]'") from None
    matplotlib.use("Agg")
    import matplotlib.pyplot as plt
    return plt


FIGURE_BYTES = 4 * 2 ** 20  # a figure's largest file (svg of a long run), with margin


def check_figure_path(path: Path) -> None:
    """BadInput before any work if the figure cannot be written."""
    _pyplot()
    if path.suffix.lower() not in (".png", ".pdf", ".svg"):
        raise BadInput(f"figure {str(path)!r}: must end in .png, .pdf or .svg")
    folder = path.parent if str(path.parent) else Path(".")
    if folder.exists() and not folder.is_dir():
        raise BadInput(f"figure {str(path)!r}: {str(folder)!r} is a file, not a folder")
    if not folder.is_dir():
        raise BadInput(f"figure {str(path)!r}: folder {str(folder)!r} does not exist")
    if path.is_dir():
        raise BadInput(f"figure {str(path)!r}: is a folder, expected a file path")
    check_path_encodable("figure", path)
    probe = folder / f".moving-slide-write-test-{os.getpid()}"
    try:
        probe.touch()
        probe.unlink()
    except OSError as error:
        raise BadInput(f"figure {str(path)!r}: folder {str(folder)!r} is not writable "
                         f"({error.strerror})") from None
    free = shutil.disk_usage(folder).free
    if free < FIGURE_BYTES:
        raise BadInput(f"figure {str(path)!r}: {free} bytes free in {str(folder)!r}, a figure "
                         f"needs up to {FIGURE_BYTES}")


def draw_comparison(path: Path, scenario: Scenario, logs: dict[str, RunLog], seed: int) -> None:
    """Write the figure of ``logs`` (one per controller, in order) to ``path``."""
    plt = _pyplot()
    fig = comparison_figure(scenario, logs, seed)
    try:  # whole or nothing at ``path``; matplotlib is told the format the name asks for
        write_atomically(path, lambda temporary: fig.savefig(temporary, dpi=80,
                                                             format=path.suffix[1:].lower()))
    finally:
        plt.close(fig)


def comparison_figure(scenario: Scenario, logs: dict[str, RunLog], seed: int):
    """The matplotlib Figure of :func:`draw_comparison`."""
    plt = _pyplot()
    names = list(logs)
    fig, axes = plt.subplots(3 + len(names), 1, figsize=(9, 2.0 * (3 + len(names))), sharex=True)
    scale = (("x error [mm]", 1e3), ("y error [mm]", 1e3), ("psi error [mrad]", 1e3))
    widths = [2.0 - 1.2 * j / max(1, len(names) - 1) for j in range(len(names))]  # widest first
    for i, (label, factor) in enumerate(scale):
        for j, name in enumerate(names):
            axes[i].plot(logs[name].t, logs[name].error[:, i] * factor, lw=widths[j], label=name,
                         color=CONTROLLER_COLOURS[j % len(CONTROLLER_COLOURS)], alpha=0.75,
                         dashes=CONTROLLER_DASHES[j % len(CONTROLLER_DASHES)], zorder=2 + j)
        axes[i].set_ylabel(label)
    axes[0].legend(ncol=len(names), fontsize=7, loc="lower left", bbox_to_anchor=(0.0, 1.02),
                   frameon=False)  # above the axes: it covers no data
    for j, name in enumerate(names):
        ax = axes[3 + j]
        for d in range(4):
            ax.plot(logs[name].t, logs[name].u[:, d], lw=0.8, label=f"u{d + 1}", color=DRIVE_COLOURS[d],
                    ls=DRIVE_STYLES[d], alpha=0.85)
        ax.set_ylabel(f"{name}\ntorque [N m]")
    axes[3].legend(ncol=4, fontsize=7, loc="lower right", bbox_to_anchor=(1.0, 1.02), frameon=False)
    first = next(iter(logs.values()))
    for ax in axes:
        for start, end in first.noise_windows:
            ax.axvspan(start, end, color="0.9", zorder=0)
        for mark, _ in first.marks:
            ax.axvline(mark, color="0.5", lw=0.5, ls=":")
        ax.grid(True, lw=0.3)
    axes[-1].set_xlabel("time [s]")
    fig.suptitle(title_settings(scenario, tuple(names), seed), fontsize=8)
    fig.tight_layout()
    return fig


def draw_attenuation(path: Path, sweep) -> None:
    """Power gain against the worst-case level a: each design's measured gain under its own
    worst case (markers with 95 % CI) on its anisotropic-norm curve ||T||_a (line)."""
    plt = _pyplot()
    fig, ax = plt.subplots(figsize=(6.5, 4.0))
    colours = {"h2": "tab:blue", "hinf": "tab:red", "anisotropic": "tab:green"}
    for name, curve in sweep.curves.items():
        ax.plot(sweep.curve_levels, curve, color=colours.get(name), lw=1.2, label=f"||T_{name}||_a")
        own = [(level, sweep.points[(level, name)].designs[name]) for level in sweep.levels]
        levels = [level for level, _ in own]
        gains = [r.power_gain for _, r in own]
        errors = [[r.power_gain - r.power_gain_ci95[0] for _, r in own],
                  [r.power_gain_ci95[1] - r.power_gain for _, r in own]]
        ax.errorbar(levels, gains, yerr=errors, fmt="o", ms=4, color=colours.get(name), capsize=2,
                    label=f"{name} under its worst case")
    ax.set_xscale("symlog", linthresh=0.1)
    ax.set_xlabel("mean anisotropy level a")
    ax.set_ylabel("power gain RMS z / RMS w")
    ax.grid(True, lw=0.3)
    ax.legend(fontsize=7)
    fig.tight_layout()
    try:
        write_atomically(path, lambda temporary: fig.savefig(temporary, dpi=90,
                                                             format=path.suffix[1:].lower()))
    finally:
        plt.close(fig)
