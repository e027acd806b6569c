"""A recording in the real Rerun web viewer (``rerun --serve-web``) in a headless Chromium,
as a browser shows it: the blueprint's panels are on screen, each with its own data.

The viewer draws on a canvas, so its panels are neither in the DOM nor in the
accessibility tree; the screenshot is checked instead: the blueprint's layout (robot and
zoom on the left, the seven Fig. 3 panels stacked on the right) must show each panel's own
Okabe-Ito colours in its own place. Skips, saying why, where Chromium is not installed
(``.ci/run`` installs it from the Debian packages ``chromium`` and ``chromium-driver``).
The page takes about 16 s to draw on 2 cores (WebAssembly and a software rasterizer), up to
two minutes when the machine is overloaded.
"""

from __future__ import annotations

from pathlib import Path

import pytest
from benchmark_modules import load

from scenarios.output.recording import ACTUAL_COLOR, DRIVE_COLORS, write_recording

web_viewer = load("web_viewer")
benchmark = load("recording")

CHAIN_GREY = (120, 120, 120)
TOP, BOTTOM, SPLIT = 0.085, 0.96, 0.40  # below the viewer's top bar, above the time bar; columns 2 : 3
FIG3 = (  # the Fig. 3 tab, top to bottom, and the colours each panel draws
    ("error x", (ACTUAL_COLOR,)), ("error y", (ACTUAL_COLOR,)), ("error psi", (ACTUAL_COLOR,)),
    ("torques", DRIVE_COLORS),
    ("measurement pose noise", DRIVE_COLORS[:3]), ("measurement velocity noise", DRIVE_COLORS[:3]),
    ("wrench noise", DRIVE_COLORS[:3]),
)


def missing_panels(image) -> list[str]:
    """The panels whose colours are not in their place on the screenshot."""
    missing = []
    height = (BOTTOM - TOP) / len(FIG3)
    for i, (name, colours) in enumerate(FIG3):
        top = TOP + i * height
        box = (SPLIT + 0.05, top + 0.3 * height, 0.99, top + 0.9 * height)  # inside the plot area
        if not all(web_viewer.colour_share(image, rgb, box, tolerance=30) > 1e-3 for rgb in colours):
            missing.append(name)
    robot = (0.02, 0.07, SPLIT - 0.02, 0.42)
    if not all(web_viewer.colour_share(image, rgb, robot, tolerance=30) > 1e-3 for rgb in (CHAIN_GREY, ACTUAL_COLOR)):
        missing.append("robot")
    return missing


@pytest.fixture(scope="module")
def browser() -> str:
    found = web_viewer.chromium()
    if found is None:
        pytest.skip("no Chromium on this machine (apt-get install chromium chromium-driver, as .ci/run does "
                    "when it runs as root with apt)")
    pytest.importorskip("websockets", reason="the DevTools protocol needs the 'websockets' test dependency")
    pytest.importorskip("PIL", reason="screenshots are decoded with Pillow (a matplotlib dependency)")
    return found


def test_the_web_viewer_shows_the_blueprint_panels(browser: str, tmp_path: Path) -> None:
    log, links, reference_path = benchmark.synthetic_run(300, seed=11)
    path = write_recording(tmp_path / "run.rrd", log, links, reference_path)
    with web_viewer.WebViewer([path], size=(1200, 800)) as viewer:
        try:
            seconds, image = viewer.wait_until(lambda image: not missing_panels(image), timeout=400, period=2.0)
        except TimeoutError:
            image = viewer.screenshot()
            (tmp_path / "viewer.png").write_bytes(viewer.screenshot_png())
            pytest.fail(f"panels not drawn: {missing_panels(image)} (screenshot {tmp_path / 'viewer.png'})")
    assert seconds < 400
    # the check is not vacuous: an empty (white) page misses every panel
    assert len(missing_panels(image * 0 + 255)) == len(FIG3) + 1
