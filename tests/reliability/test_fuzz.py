"""The fuzz test of issue 14: random scenario files (``scenario_fuzz.documents``) are loaded and
validated, and the short ones that validate are run with the CLI. No example may give a
traceback, a warning, a hang of more than 60 s or an exit code outside {0, 2, 3} (and 4, the
synthesis failure of issue 9). The default run tries 500 examples and simulates 20 of those
that validate; ``pytest -m slow`` tries 5000 and simulates 200.
"""

from __future__ import annotations

import collections
import tempfile
from pathlib import Path

import pytest
from hypothesis import HealthCheck, given, settings
from hypothesis import strategies as st
from scenario_fuzz import CONTROLLERS, check_document, documents, to_toml


def _fuzz(examples: int, simulated: int) -> collections.Counter:
    counts: collections.Counter = collections.Counter()

    @settings(max_examples=examples, deadline=None, database=None, derandomize=True,
              suppress_health_check=list(HealthCheck))
    @given(document=documents(), controller=st.sampled_from(CONTROLLERS))
    def example(document: dict, controller: str) -> None:
        with tempfile.TemporaryDirectory() as folder:
            outcome = check_document(to_toml(document), Path(folder), controller,
                                     simulate=counts["ran"] < simulated)
        counts["tried"] += 1
        counts[outcome.split(":")[0]] += 1
        if ":" in outcome:
            counts[":".join(outcome.split(":")[:2])] += 1
        if outcome.count(":") > 1:
            print(f"\nfuzz: validated, then refused by the run: {outcome.split(':', 2)[2]}")

    example()
    return counts


def _report(counts: collections.Counter) -> None:
    print(f"\nfuzz: tried {counts['tried']}, clean {counts['tried']} (refused {counts['refused']}, "
          f"valid {counts['valid'] + counts['ran']}, simulated {counts['ran']}: "
          + ", ".join(f"exit {k.split(':')[1]} x{v}" for k, v in sorted(counts.items())
                      if k.startswith("ran:")) + "), rest 0")


def test_fuzzed_scenarios_load_validate_and_run_cleanly() -> None:
    counts = _fuzz(500, 20)
    _report(counts)
    assert counts["tried"] == 500
    assert counts["ran"] == 20, counts           # enough of them validate to run 20
    assert counts["refused"] >= 100, counts      # and enough are bad input


@pytest.mark.slow
def test_fuzzed_scenarios_many() -> None:
    counts = _fuzz(5000, 200)
    _report(counts)
    assert counts["tried"] == 5000 and counts["ran"] == 200, counts
