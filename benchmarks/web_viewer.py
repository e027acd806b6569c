"""The Rerun web viewer in a headless Chromium: screenshots of a recording as a browser shows
it, and the time a recording takes to appear.

``rerun --serve-web FILE.rrd`` serves the viewer and the file; Chromium (Debian packages
``chromium``, ``chromium-driver``) loads the page headless and is driven over the Chrome
DevTools protocol on a websocket (``websockets``). The viewer draws everything on a canvas
(egui), so its panels are not in the DOM nor in the accessibility tree: what the page shows
is checked on screenshots (:func:`colour_share`).

Run: ``python benchmarks/web_viewer.py FILE.rrd [--png OUT.png] [--size 1600x1000]`` prints
the time until the recording's data is drawn; ``tests/scenarios/output/test_web_viewer.py``
uses :class:`WebViewer`.
"""

from __future__ import annotations

import argparse
import base64
import contextlib
import io
import json
import os
import shutil
import signal
import socket
import subprocess
import sys
import tempfile
import time
import urllib.parse
import urllib.request
from collections.abc import Callable, Sequence
from pathlib import Path

import numpy as np

CHROMIUM_FLAGS = ("--headless", "--no-sandbox", "--disable-gpu", "--disable-quic", "--no-first-run",
                  "--disable-background-networking", "--disable-component-update", "--disable-sync")


def chromium() -> str | None:
    """The Chromium executable, or None."""
    return next((p for p in map(shutil.which, ("chromium", "chromium-browser", "google-chrome")) if p), None)


def _free_port() -> int:
    with socket.socket() as s:
        s.bind(("127.0.0.1", 0))
        return s.getsockname()[1]


def _wait_for(url: str, timeout: float) -> bytes:
    deadline = time.monotonic() + timeout
    while True:
        try:
            with urllib.request.urlopen(url, timeout=2) as answer:
                return answer.read()
        except OSError:
            if time.monotonic() > deadline:
                raise TimeoutError(f"{url} did not answer within {timeout:g} s") from None
            time.sleep(0.1)


def decode_png(data: bytes) -> np.ndarray:
    """(H, W, 3) uint8 RGB of a PNG (Pillow, which matplotlib brings)."""
    from PIL import Image
    return np.asarray(Image.open(io.BytesIO(data)).convert("RGB"))


def colour_share(image: np.ndarray, rgb: Sequence[int], box: tuple[float, float, float, float],
                 tolerance: float = 40.0) -> float:
    """Share of the pixels within ``tolerance`` (RGB distance) of ``rgb`` in the box
    (left, top, right, bottom as fractions of the image)."""
    h, w = image.shape[:2]
    left, top, right, bottom = box
    part = image[int(top * h):int(bottom * h), int(left * w):int(right * w)].astype(float)
    if not part.size:
        return 0.0
    return float(np.mean(np.linalg.norm(part - np.asarray(rgb, float), axis=2) < tolerance))


class WebViewer:
    """``rerun --serve-web`` on ``recordings`` and a headless Chromium showing it.

    Examples
    --------
    >>> with WebViewer([Path("run.rrd")]) as viewer:  # doctest: +SKIP
    ...     image = viewer.screenshot()
    """

    def __init__(self, recordings: Sequence[Path], size: tuple[int, int] = (1600, 1000)) -> None:
        browser = chromium()
        if browser is None:
            raise FileNotFoundError("no chromium executable (apt-get install chromium chromium-driver)")
        self.size = size
        self._profile = tempfile.TemporaryDirectory(prefix="moving-slide-chromium-")
        web, grpc, debug = _free_port(), _free_port(), _free_port()
        self._rerun = subprocess.Popen(
            [sys.executable, "-m", "rerun", "--serve-web", "--web-viewer-port", str(web), "--port", str(grpc),
             *map(str, recordings)],
            stdout=subprocess.DEVNULL, stderr=subprocess.DEVNULL,
            start_new_session=True)  # `python -m rerun` runs the viewer binary as a child: end the group
        self._browser = subprocess.Popen(
            [browser, *CHROMIUM_FLAGS, f"--user-data-dir={self._profile.name}", f"--remote-debugging-port={debug}",
             f"--window-size={size[0]},{size[1]}", "about:blank"],
            stdout=subprocess.DEVNULL, stderr=subprocess.DEVNULL, start_new_session=True)
        self._ws = None
        self._stack = contextlib.ExitStack()
        self._id = 0
        try:
            _wait_for(f"http://127.0.0.1:{web}/", 30)
            targets = json.loads(_wait_for(f"http://127.0.0.1:{debug}/json", 30))
            page = next(t for t in targets if t["type"] == "page")
            from websockets.sync.client import connect
            self._ws = self._stack.enter_context(connect(page["webSocketDebuggerUrl"], max_size=None))
            self.call("Page.enable")
            self.call("Emulation.setDeviceMetricsOverride", width=size[0], height=size[1],
                      deviceScaleFactor=1, mobile=False)
            proxy = urllib.parse.quote(f"rerun+http://127.0.0.1:{grpc}/proxy", safe="")
            self.url = f"http://127.0.0.1:{web}/?url={proxy}&theme=light"
            self.opened = time.monotonic()
            self.call("Page.navigate", url=self.url)
        except BaseException:
            self.close()
            raise

    def call(self, method: str, **params: object) -> dict:
        """One DevTools command; its result (events in between are dropped)."""
        self._id += 1
        self._ws.send(json.dumps({"id": self._id, "method": method, "params": params}))
        while True:
            message = json.loads(self._ws.recv(timeout=60))
            if message.get("id") == self._id:
                if "error" in message:
                    raise RuntimeError(f"{method}: {message['error']}")
                return message.get("result", {})

    def screenshot_png(self) -> bytes:
        return base64.b64decode(self.call("Page.captureScreenshot", format="png")["data"])

    def screenshot(self) -> np.ndarray:
        return decode_png(self.screenshot_png())

    def wait_until(self, drawn: Callable[[np.ndarray], bool], timeout: float = 120.0,
                   period: float = 0.5) -> tuple[float, np.ndarray]:
        """Seconds from opening the page until ``drawn(screenshot)`` holds, and that screenshot;
        TimeoutError after ``timeout`` s."""
        while True:
            try:
                image = self.screenshot()
            except (RuntimeError, TimeoutError):  # the page is being replaced, or busy loading
                image = None
            if image is not None and drawn(image):
                return time.monotonic() - self.opened, image
            if time.monotonic() - self.opened > timeout:
                raise TimeoutError(f"the viewer did not draw the recording within {timeout:g} s")
            time.sleep(period)

    def close(self) -> None:
        self._stack.close()
        for process in (self._browser, self._rerun):  # each leads its own process group
            with contextlib.suppress(ProcessLookupError):
                os.killpg(process.pid, signal.SIGTERM)
            try:
                process.wait(timeout=10)
            except subprocess.TimeoutExpired:
                with contextlib.suppress(ProcessLookupError):
                    os.killpg(process.pid, signal.SIGKILL)
                process.wait()
        self._profile.cleanup()

    def __enter__(self) -> WebViewer:  # noqa: PYI034
        return self

    def __exit__(self, *exc: object) -> None:
        self.close()


def data_drawn(image: np.ndarray) -> bool:
    """The recording's series are on screen: the torque colours (Okabe-Ito orange and
    bluish green) in the right half."""
    return all(colour_share(image, rgb, (0.45, 0.05, 1.0, 0.95)) > 1e-4 for rgb in ((230, 159, 0), (0, 158, 115)))


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("recordings", type=Path, nargs="+")
    parser.add_argument("--png", type=Path, default=None, help="save the screenshot there")
    parser.add_argument("--size", default="1600x1000", help="window WIDTHxHEIGHT")
    parser.add_argument("--settle", type=float, default=0.0, help="seconds to wait before the screenshot")
    parser.add_argument("--timeout", type=float, default=300.0, help="seconds to wait for the data")
    args = parser.parse_args()
    size = tuple(int(v) for v in args.size.split("x"))
    with WebViewer(args.recordings, size) as viewer:
        seconds, _ = viewer.wait_until(data_drawn, timeout=args.timeout)
        print(f"{', '.join(map(str, args.recordings))}: drawn {seconds:.1f} s after opening the page")
        if args.png is not None:
            time.sleep(args.settle)
            args.png.write_bytes(viewer.screenshot_png())


if __name__ == "__main__":
    main()
