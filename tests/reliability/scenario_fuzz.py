"""Random scenario files for the fuzz test: valid and invalid values, wrong types, extremes and
broken structure, over every field of the Scenario dataclass tree (read from the dataclasses,
so a field added later is fuzzed too), written as TOML text.

``check_document`` loads one document through the CLI's reader and, when it validates and
``simulate`` is set, runs it with the CLI; it returns what happened, and raises only for
what the issue forbids (a traceback, a warning, a hang, an exit code outside the allowed set).
"""

from __future__ import annotations

import contextlib
import dataclasses
import io
import json
import math
import signal
import typing
import warnings
from pathlib import Path
from typing import Any

from hypothesis import strategies as st

from scenarios.cli.main import main
from scenarios.definition.settings import CONTROLLERS, Scenario, load_scenario
from scenarios.definition.trajectory import KINDS

# 0 completed, 2 bad input, 3 diverged; 4: a synthesis without a verified gain (issue 9's
# exception hierarchy, EXIT_SYNTHESIS, once merged)
ALLOWED_EXITS = frozenset({0, 2, 3, 4})
HANG_S = 60
# a short run unless the example overrides it: 2.9 s of S, no noise windows
SHORT = {"trajectory": {"motion": 2.0, "ramp": 0.5, "rest": 0.2},
         "disturbance": {"measurement": {"windows": []}}}
SIMULATED_S = 4.0  # examples that validate and run no longer than this are simulated


def _tables(cls: type) -> dict[str, dict[str, Any]]:
    """{table path: {field: type hint}} of the dataclass tree under ``cls``."""
    hints = typing.get_type_hints(cls)
    out: dict[str, dict[str, Any]] = {"": {}}
    for f in dataclasses.fields(cls):
        hint = hints[f.name]
        if dataclasses.is_dataclass(hint):
            for path, fields in _tables(hint).items():
                out[f"{f.name}.{path}" if path else f.name] = fields
        else:
            out[""][f.name] = hint
    return out


TABLES = _tables(Scenario)
del TABLES[""]["trajectory"]  # an abstract kind: its fields are those of the kinds
TABLES["trajectory"] = {"kind": str}
for _kind in KINDS.values():
    TABLES["trajectory"].update(_tables(_kind)[""])
TABLES = {path.replace("controllers.mpc_tuned", "controllers.mpc-tuned"): fields
          for path, fields in TABLES.items() if fields}

EXTREMES = (0.0, -0.0, 1.0, -1.0, 1e300, -1e300, 1e-300, 5e-324, 1.7976931348623157e308,
            math.nan, math.inf, -math.inf, 1e12, 1e-12, 1e13, 1e-13)
numbers = st.one_of(st.sampled_from(EXTREMES), st.floats(allow_nan=True, allow_infinity=True),
                    st.floats(min_value=-3, max_value=3).map(lambda e: 10.0 ** e))
integers = st.one_of(st.integers(-3, 3000), st.sampled_from((0, -1, 2 ** 63, -(2 ** 63) - 1, 10 ** 30)),
                     st.integers())
scalars = st.one_of(numbers, integers, st.booleans(), st.text(max_size=12))
values = st.recursive(scalars, lambda inner: st.one_of(st.lists(inner, max_size=4),
                                                       st.dictionaries(st.text(max_size=6), inner, max_size=3)),
                      max_leaves=8)


def _value_for(hint: Any) -> st.SearchStrategy:
    """Mostly values of the field's own type (so many documents validate), often anything."""
    if hint is str:
        typed = st.one_of(st.sampled_from(sorted(KINDS)), st.text(max_size=30))
        return st.one_of(typed, values)
    typed = {float: numbers, int: integers, bool: st.booleans(), str: st.text(max_size=30)}.get(hint)
    if typing.get_origin(hint) is tuple:
        typed = st.lists(st.one_of(numbers, st.lists(numbers, max_size=3)), max_size=4)
    return st.one_of(typed, values) if typed is not None else values


@st.composite
def documents(draw) -> dict:
    """A scenario document: the short base, some fields of some tables set, sometimes a key
    or a table that does not exist, sometimes a table where a value belongs."""
    document: dict = json.loads(json.dumps(SHORT))
    for path in draw(st.lists(st.sampled_from(sorted(TABLES)), max_size=4, unique=True)):
        fields = TABLES[path]
        table = document
        for part in [p for p in path.split(".") if p]:
            table = table.setdefault(part, {})
            if not isinstance(table, dict):
                break
        else:
            for name in draw(st.lists(st.sampled_from(sorted(fields)), max_size=3, unique=True)):
                table[name] = draw(_value_for(fields[name]))
    if draw(st.integers(0, 9)) == 0:
        document[draw(st.text(min_size=1, max_size=8))] = draw(values)
    return document


def _key(name: str) -> str:
    bare = name and all(c.isascii() and (c.isalnum() or c in "-_") for c in name)
    return name if bare else json.dumps(name)


def _toml_value(value: Any) -> str:
    if isinstance(value, bool):
        return "true" if value else "false"
    if isinstance(value, int):
        return str(value)
    if isinstance(value, float):
        return "nan" if math.isnan(value) else ("inf" if value > 0 else "-inf") if math.isinf(value) else repr(value)
    if isinstance(value, str):
        return json.dumps(value)
    if isinstance(value, list):
        return "[" + ", ".join(map(_toml_value, value)) + "]"
    return "{" + ", ".join(f"{_key(k)} = {_toml_value(v)}" for k, v in value.items()) + "}"


def to_toml(document: dict, prefix: str = "") -> str:
    """TOML text of ``document``: scalars first, then one [table] per nested table."""
    lines = [f"{_key(k)} = {_toml_value(v)}" for k, v in document.items() if not isinstance(v, dict)]
    for key, value in document.items():
        if isinstance(value, dict):
            name = f"{prefix}.{_key(key)}" if prefix else _key(key)
            lines.append(f"\n[{name}]")
            lines.append(to_toml(value, name))
    return "\n".join(lines)


class Hang(Exception):
    """An example ran past HANG_S."""


@contextlib.contextmanager
def _deadline(seconds: int):
    def expire(number, frame):
        raise Hang(f"no answer after {seconds} s")
    previous = signal.signal(signal.SIGALRM, expire)
    signal.alarm(seconds)
    try:
        yield
    finally:
        signal.alarm(0)
        signal.signal(signal.SIGALRM, previous)


def _cli(argv: list[str]) -> tuple[int, str, str]:
    out, err = io.StringIO(), io.StringIO()
    with contextlib.redirect_stdout(out), contextlib.redirect_stderr(err):
        try:
            code = main(argv)
        except SystemExit as stop:
            code = int(stop.code or 0)
    return code, out.getvalue(), err.getvalue()


def check_document(text: str, folder: Path, controller: str, simulate: bool) -> str:
    """Load ``text`` as a scenario file (and run it if it validates, is short and ``simulate``);
    return 'refused', 'valid' or 'ran:<exit code>' ('ran:2:<the line>' for a run refused
    after it validated, e.g. by the controller's own checks). Raises AssertionError (or Hang) for a
    traceback, a warning, an exit code outside ALLOWED_EXITS or more than one error line."""
    path = folder / "fuzz.toml"
    path.write_bytes(text.encode("utf-8", "surrogatepass"))
    with warnings.catch_warnings(), _deadline(HANG_S):
        warnings.simplefilter("error")  # a warning reaching the user fails the example
        try:
            scenario = load_scenario(str(path))
        except ValueError as error:
            assert "\n" not in str(error).strip(), str(error)
            return "refused"
        if not simulate or scenario.duration > SIMULATED_S:
            return "valid"
        code, out, err = _cli(["run", str(path), "--controller", controller, "--json",
                               "--out", str(folder / "fuzz.rrd")])
    assert code in ALLOWED_EXITS, (code, err)
    assert "Traceback" not in err, err
    if code in (0, 3):
        assert json.loads(out)["controller"] == controller
        return f"ran:{code}"
    assert len(err.strip().splitlines()) == 1, err
    return f"ran:{code}:{err.strip()}"


__all__ = ["CONTROLLERS", "check_document", "documents", "to_toml"]
