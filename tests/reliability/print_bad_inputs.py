"""Print every bad input of ``bad_inputs.CASES`` with the exit code and the line it prints:
``python tests/reliability/print_bad_inputs.py`` (Markdown table, for reports)."""

from __future__ import annotations

import os
import sys
import tempfile
from pathlib import Path

sys.path.insert(0, str(Path(__file__).parent))
from bad_inputs import CASES, run_case  # noqa: E402


def main() -> None:
    os.environ.setdefault("MOVING_SLIDE_CACHE", "off")
    print("| case | input | exit | line printed |\n| --- | --- | --- | --- |")
    for case in CASES:
        with tempfile.TemporaryDirectory() as folder:
            tmp = Path(folder)
            code, err = run_case(case, tmp)
            shown = " ".join(case.arguments(tmp)).replace(folder, "TMP")
            if case.toml:
                text = case.toml.encode("utf-8", "surrogateescape").decode("utf-8", "backslashreplace")
                text = text.strip().replace("\n", "; ")
                shown += "  with TOML: " + (text if len(text) <= 100 else text[:100] + "...")
            line = err.strip().replace(folder, "TMP")
        print(f"| {case.id} | `{shown}` | {code} | `{line}` |")


if __name__ == "__main__":
    main()
