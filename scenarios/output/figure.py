"""A Fig.-3-style figure of a comparison: errors of x, y, psi and each controller's torques
over time, the noise windows shaded and the segment changes marked (matplotlib, optional).

Colours are Okabe & Ito's colour-blind-safe palette: the controllers take five of its
colours, the drives u1-u4 the others (black, blue, grey, yellow-brown) with a line style each,
so no colour means both a controller and a drive. Lines that overlap stay visible: each
controller has its own dash pattern, and the lines are drawn widest first, half transparent.
The title states the settings the runs were made with (:func:`title_settings`).
"""

from __future__ import annotations

from pathlib import Path

from moving_slide.errors import BadInput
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


def draw_comparison(path: Path, scenario: Scenario, logs: dict[str, RunLog], seed: int) -> None:
    """Write the figure of ``logs`` (one per controller, in order) to ``path``."""
    plt = _pyplot()
    fig = comparison_figure(scenario, logs, seed)
    fig.savefig(path, dpi=80)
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
