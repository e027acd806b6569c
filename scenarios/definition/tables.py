"""Build a settings dataclass from a TOML table, checked once at the edge.

Unknown keys are rejected with a did-you-mean; values are checked against the field's type
annotation (with ints accepted where floats are expected, lists turned into tuples, tables
into dicts for ``Mapping`` fields; an optional field is ``None`` by leaving its key out); range
checks, non-finite numbers included, stay in each dataclass's ``__post_init__`` (a nan or inf
that one lets through is still refused here). Every error is a ``ValueError`` whose
message starts with the dotted path of the offending field.

Two checks hold for every field of every table, so a new field inherits them:

- **Magnitudes.** Every number is 0 or of magnitude in [MIN_MAGNITUDE, MAX_MAGNITUDE] =
  [1e-12, 1e12], and every integer lies in [-2^63, 2^63). The settings are SI quantities of
  a 0.3 m robot (lengths ~0.1 m, times ~1e-3..1e2 s, weights and stds ~1e-5..1e2); the range
  keeps products of four of them (a squared weight times a squared std, a covariance of
  squares) inside double precision's normal range (1e-308..1e308) with room to spare, so no
  finite input overflows downstream. An integer must fit numpy's int64 (seeds, counts).
- **Aliases.** A key may be written with '-' for '_' (``mpc-tuned``); two keys of one table
  that name the same field (``mpc-tuned`` and ``mpc_tuned``) are refused, never merged.
"""

from __future__ import annotations

import dataclasses
import difflib
import math
import types
import typing
from collections.abc import Mapping
from typing import Any, TypeVar

from moving_slide.errors import BadInput

T = TypeVar("T")

MIN_MAGNITUDE = 1e-12
MAX_MAGNITUDE = 1e12
INT_RANGE = (-(2 ** 63), 2 ** 63 - 1)


def _check_magnitude(value: float, where: str) -> None:
    size = abs(value)
    if math.isfinite(size) and size != 0.0 and not MIN_MAGNITUDE <= size <= MAX_MAGNITUDE:
        raise BadInput(f"{where}: {value!r} is out of the range of a setting: allowed 0 or "
                         f"{MIN_MAGNITUDE:g} <= |value| <= {MAX_MAGNITUDE:g}")


def did_you_mean(name: str, choices: typing.Iterable[str]) -> str:
    """' (did you mean 'x'?)' for the closest choice, or ''."""
    by_lower = {choice.lower(): choice for choice in choices}
    close = difflib.get_close_matches(name.lower(), list(by_lower), n=1, cutoff=0.6)
    return f" (did you mean '{by_lower[close[0]]}'?)" if close else ""


def _type_name(hint: Any) -> str:
    origin = typing.get_origin(hint)
    if origin is Mapping:
        return f"a table of {_type_name(typing.get_args(hint)[1])}s"
    if origin is tuple:
        args = typing.get_args(hint)
        if len(args) == 2 and args[1] is Ellipsis:
            return f"a list of {_type_name(args[0])}"
        return f"a list of {len(args)} ({', '.join(_type_name(a) for a in args)})"
    if origin in (typing.Union, types.UnionType):
        return " or ".join(_type_name(a) for a in _written(hint))
    return {float: "a number", int: "an integer", bool: "true or false", str: "a string"}.get(
        hint, getattr(hint, "__name__", str(hint))
    )


def coerce(value: Any, hint: Any, where: str) -> Any:
    """Check ``value`` against the annotation ``hint``; return it in the field's type."""
    origin = typing.get_origin(hint)
    if origin in (typing.Union, types.UnionType):
        out_of_range = None
        for option in _written(hint):
            try:
                return coerce(value, option, where)
            except ValueError as error:  # the type fits but the value is out of range: say that
                out_of_range = out_of_range or (error if "out of the range" in str(error) else None)
        if out_of_range is not None:
            raise out_of_range
        raise BadInput(f"{where}: expected {_type_name(hint)}, got {value!r}")
    if origin is Mapping:  # a table of names to values, e.g. plant.randomise
        if not isinstance(value, Mapping):
            raise BadInput(f"{where}: expected {_type_name(hint)}, got {value!r}")
        return {key: coerce(v, typing.get_args(hint)[1], f"{where}.{key}") for key, v in value.items()}
    if origin is tuple:
        args = typing.get_args(hint)
        if not isinstance(value, (list, tuple)):
            raise BadInput(f"{where}: expected {_type_name(hint)}, got {value!r}")
        if len(args) == 2 and args[1] is Ellipsis:
            return tuple(coerce(v, args[0], f"{where}[{i}]") for i, v in enumerate(value))
        if len(value) != len(args):
            raise BadInput(f"{where}: expected {_type_name(hint)}, got {len(value)} values")
        return tuple(coerce(v, a, f"{where}[{i}]") for i, (v, a) in enumerate(zip(value, args)))
    if hint is float:  # nan / inf pass here: the dataclass's range check names the range
        if isinstance(value, bool) or not isinstance(value, (int, float)):
            raise BadInput(f"{where}: expected a number, got {value!r}")
        if isinstance(value, int) and not INT_RANGE[0] <= value <= INT_RANGE[1]:
            raise BadInput(f"{where}: {value!r} is out of the range of a setting: allowed 0 or "
                             f"{MIN_MAGNITUDE:g} <= |value| <= {MAX_MAGNITUDE:g}")
        _check_magnitude(float(value), where)
        return float(value)
    if hint is int:
        if isinstance(value, bool) or not isinstance(value, int):
            raise BadInput(f"{where}: expected an integer, got {value!r}")
        if not INT_RANGE[0] <= value <= INT_RANGE[1]:
            raise BadInput(f"{where}: {value} is out of the range of an integer setting: "
                             f"allowed [{INT_RANGE[0]}, {INT_RANGE[1]}] (int64)")
        return value
    if hint is type(None):  # TOML has no null: an optional field is given a value or omitted
        raise BadInput(f"{where}: expected {_type_name(hint)}, got {value!r}")
    if hint is bool or hint is str:
        if not isinstance(value, hint):
            raise BadInput(f"{where}: expected {_type_name(hint)}, got {value!r}")
        return value
    if isinstance(hint, type) and isinstance(value, hint):  # built already (a trajectory by its kind)
        return value
    if dataclasses.is_dataclass(hint):
        # a polymorphic field (a disturbance stream) picks its class from the table itself
        chooser = getattr(hint, "table_class", None)
        return from_table(hint if chooser is None else chooser(value, where), value, where)
    if isinstance(hint, type) and isinstance(value, hint):  # built already (a trajectory kind)
        return value
    if isinstance(hint, type) and not isinstance(value, Mapping):  # a value where a table belongs
        raise BadInput(f"{where}: expected a table, got {value!r}")
    raise TypeError(f"unsupported settings annotation {hint!r} at {where}")


def from_table(cls: type[T], table: Any, where: str) -> T:
    """Instantiate dataclass ``cls`` from a TOML table located at ``where``."""
    if not isinstance(table, Mapping):
        raise BadInput(f"{where}: expected a table, got {table!r}")
    hints = typing.get_type_hints(cls)
    # a field whose metadata says where it comes from ("from": "timing.Ts") is set there
    names = [f.name for f in dataclasses.fields(cls) if f.init and "from" not in f.metadata]
    table = canonical_keys(table, where)
    for key in table:
        if key not in names:
            shown = key if key.isprintable() and key.strip() else repr(key)
            raise BadInput(
                f"{where}.{shown}: unknown key{did_you_mean(key, names)}; allowed: {', '.join(names)}"
            )
    defaults = {f.name: f.default for f in dataclasses.fields(cls)}
    values = {key: coerce(_over_default(value, defaults[key]), hints[key], f"{where}.{key}")
              for key, value in table.items()}
    try:
        built = cls(**values)
    except ValueError as error:
        message = str(error)
        raise BadInput(message if message.startswith(where) else f"{where}: {message}") from None
    for key, value in values.items():  # the net under the range checks: no nan / inf gets in
        if not _finite(value):
            raise BadInput(f"{where}.{key}: must be finite, got {table[key]!r}")
    return built


def canonical_keys(table: Mapping[str, Any], where: str) -> dict[str, Any]:
    """``table`` with '-' in its keys read as '_'; ValueError if two keys then name one field."""
    seen: dict[str, str] = {}
    canonical: dict[str, Any] = {}
    for key, value in table.items():
        name = key.replace("-", "_")
        if name in seen:
            raise BadInput(f"{where}: keys {seen[name]!r} and {key!r} name the same field "
                             f"{name!r}; keep one")
        seen[name] = key
        canonical[name] = value
    return canonical


def _over_default(value: Any, default: Any) -> Any:
    """A sub-table fills in from the field's default instance (when it is of the kind the
    table names): ``[disturbance.measurement] windows = ...`` keeps the default std."""
    if not (isinstance(value, Mapping) and dataclasses.is_dataclass(default)):
        return value
    if value.get("kind", getattr(default, "kind", None)) != getattr(default, "kind", None):
        return value
    # only what the field's default sets apart from its class's own defaults (the rest the
    # class fills in itself, and the finite-value net then sees only what a file wrote)
    base = {f.name: getattr(default, f.name) for f in dataclasses.fields(default)
            if f.init and getattr(default, f.name) != f.default
            and not dataclasses.is_dataclass(getattr(default, f.name))}
    return {**base, **value}


def _written(hint: Any) -> tuple[Any, ...]:
    """The options of a union that a TOML file can write (None, the default of an optional
    field, is written by leaving the key out)."""
    return tuple(option for option in typing.get_args(hint) if option is not type(None))


def _finite(value: Any) -> bool:
    if isinstance(value, float):
        return math.isfinite(value)
    if isinstance(value, Mapping):
        return all(map(_finite, value.values()))
    return all(map(_finite, value)) if isinstance(value, tuple) else True
