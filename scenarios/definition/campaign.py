"""Campaign files (TOML): one scenario (or a list of them), controllers, seeds, and a grid of
scenario fields varied over many runs.

A campaign is validated whole before anything runs: every key of ``[grid]`` and ``[zip]`` is
a dotted field of the scenario (``"plant.payload_mass"``, ``"controllers.anisotropic.a"``),
every value has that field's type, and every combination builds a valid
:class:`~scenarios.definition.settings.Scenario`. Each error is one ``ValueError`` line that
names the key, the value and the allowed range.

Examples
--------
>>> from scenarios.definition.campaign import campaign_from_dict
>>> c = campaign_from_dict({"scenario": "paper-identical", "controllers": ["h2"],
...                         "seeds": {"from": 1, "count": 2},
...                         "grid": {"controllers.h2.Qy": [0.05, 0.1]}}, "example")
>>> c.runs, [cell.label for cell in c.cells]
(4, ['controllers.h2.Qy=0.05', 'controllers.h2.Qy=0.1'])
"""

from __future__ import annotations

import copy
import dataclasses
import hashlib
import itertools
import json
import typing
from dataclasses import dataclass
from pathlib import Path
from typing import Any

from moving_slide.errors import BadInput
from scenarios.definition.files import read_toml
from scenarios.definition.settings import CONTROLLERS, Scenario, read_scenario_table, scenario_from_dict, scenario_path
from scenarios.definition.tables import canonical_keys, coerce, did_you_mean

DATA = Path(__file__).parent / "data" / "campaigns"
MAX_RUNS = 1_000_000
MAX_SEEDS = 1_000_000
SCENARIO_AXIS = "scenario"
TOP_KEYS = ("description", "scenario", "controllers", "seeds", "grid", "zip")


@dataclass(frozen=True)
class Cell:
    """One point of the grid: its axis values (in axis order) and the scenario they give."""

    index: int
    values: tuple[tuple[str, Any], ...]
    scenario: Scenario

    @property
    def label(self) -> str:
        return ", ".join(f"{key}={_text(value)}" for key, value in self.values) or "(base)"


@dataclass(frozen=True)
class Campaign:
    """A validated campaign: ``cells`` x ``controllers`` x ``seeds`` runs."""

    name: str
    description: str
    controllers: tuple[str, ...]
    seeds: tuple[int, ...]
    axes: tuple[str, ...]
    cells: tuple[Cell, ...]
    digest: str  # hash of the resolved campaign (every cell's full scenario), names a results folder

    @property
    def runs(self) -> int:
        return len(self.cells) * len(self.controllers) * len(self.seeds)


def _text(value: Any) -> str:
    return json.dumps(value) if isinstance(value, (list, tuple)) else str(value)


def _field_hints(cls: type) -> dict[str, Any]:
    """Fields of ``cls`` and, for a polymorphic table (a disturbance stream, whose ``kind``
    picks a subclass), those of every kind: the built scenario checks the kind's own."""
    hints: dict[str, Any] = {}
    for kind in (cls, *_subclasses(cls)) if hasattr(cls, "table_class") else (cls,):
        names = {f.name for f in dataclasses.fields(kind) if f.init}
        for name, hint in typing.get_type_hints(kind).items():
            if name in names:
                hints.setdefault(name, hint)
    return hints


def _subclasses(cls: type) -> list[type]:
    return [sub for direct in cls.__subclasses__() for sub in (direct, *_subclasses(direct))]


def field_hint(dotted: str, where: str) -> Any:
    """The type annotation of the scenario field ``dotted`` (ValueError naming it if unknown)."""
    cls: Any = Scenario
    parts = dotted.split(".")
    for depth, part in enumerate(parts):
        hints = _field_hints(cls)
        name = part.replace("-", "_") if depth == 1 and parts[0] == "controllers" else part
        if name not in hints:
            prefix = ".".join(parts[:depth]) or "the scenario"
            raise BadInput(f"{where}: {dotted!r} is not a scenario field: {prefix} has no "
                             f"{part!r}{did_you_mean(name, hints)}; allowed there: "
                             f"{', '.join(sorted(hints))}")
        hint = hints[name]
        if depth < len(parts) - 1 and not dataclasses.is_dataclass(hint):
            raise BadInput(f"{where}: {dotted!r} is not a scenario field: "
                             f"{'.'.join(parts[:depth + 1])} is a value, not a table")
        cls = hint
    if dataclasses.is_dataclass(cls):
        raise BadInput(f"{where}: {dotted!r} is a table; name one of its fields "
                         f"({', '.join(sorted(_field_hints(cls)))})")
    return cls


def _axis_values(table: Any, where: str) -> dict[str, list[Any]]:
    if not isinstance(table, dict):
        raise BadInput(f"{where}: expected a table of \"dotted.key\" = [values], got {table!r}")
    axes: dict[str, list[Any]] = {}
    for key, values in table.items():
        at = f"{where}.{json.dumps(key)}"
        if key == SCENARIO_AXIS:
            raise BadInput(f"{at}: vary the scenario with the top-level 'scenario = [...]' list")
        hint = field_hint(key, at)
        if not isinstance(values, list):
            raise BadInput(f"{at}: expected a list of values, got {values!r}")
        if not values:
            raise BadInput(f"{at}: the list is empty; give at least one value")
        axes[key] = [coerce(value, hint, f"{at}[{i}]") for i, value in enumerate(values)]
    return axes


def _seeds(value: Any) -> tuple[int, ...]:
    if isinstance(value, dict):
        unknown = set(value) - {"from", "count"}
        if unknown:
            raise BadInput(f"seeds.{sorted(unknown)[0]}: unknown key; allowed: from, count")
        start, count = value.get("from", 1), value.get("count", 1)
        for key, number, low in (("from", start, 0), ("count", count, 1)):
            if isinstance(number, bool) or not isinstance(number, int) or not low <= number <= MAX_SEEDS:
                raise BadInput(f"seeds.{key}: must be an integer in [{low}, {MAX_SEEDS}], got {number!r}")
        return tuple(range(start, start + count))
    if isinstance(value, list) and value:
        for i, seed in enumerate(value):
            if isinstance(seed, bool) or not isinstance(seed, int) or seed < 0:
                raise BadInput(f"seeds[{i}]: must be an integer >= 0, got {seed!r}")
        if len(set(value)) != len(value):
            raise BadInput(f"seeds: each seed once, got {value!r}")
        return tuple(value)
    raise BadInput(f"seeds: expected {{from = N, count = M}} or a non-empty list of integers, "
                     f"got {value!r}")


def _controllers(value: Any) -> tuple[str, ...]:
    if value is None:
        return CONTROLLERS
    if not isinstance(value, list) or not value:
        raise BadInput(f"controllers: expected a non-empty list of names, got {value!r}")
    for i, name in enumerate(value):
        if name not in CONTROLLERS:
            raise BadInput(f"controllers[{i}]: {name!r} is unknown{did_you_mean(str(name), CONTROLLERS)}; "
                             f"allowed: {', '.join(CONTROLLERS)}")
    if len(set(value)) != len(value):
        raise BadInput(f"controllers: each controller once, got {value!r}")
    return tuple(value)


def _set_dotted(table: dict, dotted: str, value: Any) -> None:
    parts = dotted.split(".")
    if parts[0] == "controllers" and len(parts) > 1:
        parts[1] = parts[1].replace("-", "_")
    node = table
    for part in parts[:-1]:
        child = node.setdefault(part, {})
        if not isinstance(child, dict):
            raise BadInput(f"{dotted}: the scenario sets {part!r} to a value, not a table")
        node = child
    node[parts[-1]] = list(value) if isinstance(value, tuple) else value


def _normalised_controllers(table: dict) -> dict:
    table = copy.deepcopy(table)
    controllers = table.get("controllers")
    if isinstance(controllers, dict):
        table["controllers"] = canonical_keys(controllers, "controllers")
    return table


def _combinations(grid: dict[str, list], zipped: dict[str, list]) -> list[tuple[tuple[str, Any], ...]]:
    lengths = {len(v) for v in zipped.values()}
    if len(lengths) > 1:
        raise BadInput("zip: every list must have the same length, got "
                         + ", ".join(f"{k!r}: {len(v)}" for k, v in zipped.items()))
    zip_rows = list(zip(*zipped.values())) if zipped else [()]
    combos = []
    for crossed in itertools.product(*grid.values()):
        for row in zip_rows:
            combos.append(tuple(zip(grid, crossed)) + tuple(zip(zipped, row)))
    return combos


def scenario_digest(scenario: Scenario) -> str:
    """Hash of a scenario's full resolved settings (its name aside: it only names files)."""
    settings = dataclasses.asdict(scenario)
    settings.pop("name")
    text = json.dumps(settings, sort_keys=True, default=repr)
    return hashlib.sha256(text.encode()).hexdigest()


def campaign_from_dict(document: dict, source: str, base_dir: Path | None = None) -> Campaign:
    """A validated :class:`Campaign` from a parsed TOML document (``source`` names it)."""
    try:
        return _campaign(document, source, base_dir or Path("."))
    except ValueError as error:
        raise BadInput(f"{source}: {error}") from None


def _campaign(document: dict, source: str, base_dir: Path) -> Campaign:
    for key in document:
        if key not in TOP_KEYS:
            raise BadInput(f"{key}: unknown key{did_you_mean(key, TOP_KEYS)}; allowed: {', '.join(TOP_KEYS)}")
    description = document.get("description", "")
    if not isinstance(description, str):
        raise BadInput(f"description: expected a string, got {description!r}")
    names = document.get("scenario")
    if isinstance(names, str):
        names = [names]
    if not isinstance(names, list) or not names or not all(isinstance(n, str) for n in names):
        raise BadInput(f"scenario: expected a shipped name or .toml path, or a non-empty list of "
                         f"them, got {document.get('scenario')!r}")
    if len(set(names)) != len(names):
        raise BadInput(f"scenario: each scenario once, got {names!r}")
    controllers = _controllers(document.get("controllers"))
    seeds = _seeds(document.get("seeds", {"from": 1, "count": 1}))
    grid = _axis_values(document.get("grid", {}), "grid")
    zipped = _axis_values(document.get("zip", {}), "zip")
    both = set(grid) & set(zipped)
    if both:
        raise BadInput(f"zip.{json.dumps(sorted(both)[0])}: also in [grid]; vary a key in one of them")
    combos = _combinations(grid, zipped)
    runs = len(names) * len(combos) * len(controllers) * len(seeds)
    if runs > MAX_RUNS:
        raise BadInput(f"the campaign has {runs:,} runs ({len(names)} scenarios x {len(combos)} grid "
                         f"cells x {len(controllers)} controllers x {len(seeds)} seeds), allowed "
                         f"<= {MAX_RUNS:,}")
    tables, folders = {}, {}
    for name in names:
        resolved = name if not name.endswith(".toml") or Path(name).is_absolute() else str(base_dir / name)
        try:
            tables[name] = _normalised_controllers(read_scenario_table(resolved))
            folders[name] = scenario_path(resolved).parent   # files a scenario names (a CSV path)
        except ValueError as error:
            raise BadInput(f"scenario = {name!r}: {error}") from None
    axes = ((SCENARIO_AXIS,) if len(names) > 1 else ()) + tuple(grid) + tuple(zipped)
    cells = []
    for name in names:
        for combo in combos:
            table = copy.deepcopy(tables[name])
            for key, value in combo:
                _set_dotted(table, key, value)
            values = ((SCENARIO_AXIS, table["name"]),) if len(names) > 1 else ()
            values += combo
            where = f"cell {len(cells)} ({', '.join(f'{k}={_text(v)}' for k, v in values) or 'base'})"
            cells.append(Cell(len(cells), values, scenario_from_dict(table, where, folders[name])))
    digest = hashlib.sha256(json.dumps(
        [controllers, seeds, [[list(map(_text, dict(c.values).values())), scenario_digest(c.scenario)]
                              for c in cells]], default=repr).encode()).hexdigest()
    return Campaign(name=tables[names[0]]["name"] if len(names) == 1 else "+".join(
        t["name"] for t in tables.values()), description=description, controllers=controllers,
        seeds=seeds, axes=axes, cells=tuple(cells), digest=digest)


def shipped_campaigns() -> list[str]:
    return sorted(p.stem for p in DATA.glob("*.toml"))


def load_campaign(name_or_path: str) -> Campaign:
    """Load and validate a campaign by shipped name or ``.toml`` path."""
    path = Path(name_or_path)
    if path.suffix != ".toml" and path.parent == Path("."):
        shipped = DATA / f"{name_or_path}.toml"
        if not shipped.is_file():
            names = shipped_campaigns()
            raise BadInput(f"unknown campaign {name_or_path!r}{did_you_mean(name_or_path, names)}; "
                             f"shipped: {', '.join(names)}, or give a path to a .toml file")
        path = shipped
    document = read_toml("campaign file", path)
    return campaign_from_dict(document, str(path), path.parent)
