"""The README's "Python API" section is code that runs: its fenced python blocks, executed in
order in one namespace (on the short scenario they build), do what the text says."""

from __future__ import annotations

import contextlib
import io
import re
from pathlib import Path

ROOT = Path(__file__).resolve().parents[1]


def api_blocks() -> list[str]:
    text = (ROOT / "README.md").read_text(encoding="utf-8")
    section = text.split("\n## Python API\n", 1)[1].split("\n## ", 1)[0]
    return re.findall(r"```python\n(.*?)```", section, flags=re.S)


def test_the_python_api_section_runs(tmp_path, monkeypatch):
    blocks = api_blocks()
    assert len(blocks) == 5
    monkeypatch.chdir(tmp_path)
    namespace: dict = {"__name__": "readme"}
    printed = io.StringIO()
    with contextlib.redirect_stdout(printed):
        for block in blocks:
            exec(compile(block, "README.md", "exec"), namespace)
    ns = namespace
    assert ns["short"].duration == 1.2 and ns["short"].controllers.hinf.Qy == 0.7
    assert ns["outcome"].log.status == "completed" and ns["outcome"].controller == "mpc"
    assert abs(ns["result"].gamma - ns["result"].norms["anisotropic"]) <= 1e-5 * ns["result"].gamma
    assert ns["mine"].controller == "softened-hinf" and ns["mine"].log.status == "completed"
    hinf = ns["outcomes"]["hinf"].log
    assert (abs(ns["mine"].log.u) < abs(hinf.u).max()).all()      # the softened law is softer
    assert list(ns["outcomes"]) == ["mpc", "mpc-tuned", "h2", "hinf", "anisotropic"]
    assert len(ns["claims"]) >= 1 and printed.getvalue().count("\n") >= 4
    assert not list(tmp_path.iterdir())                            # nothing recorded
