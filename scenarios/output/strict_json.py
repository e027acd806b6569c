"""Strict JSON: every document the CLI prints parses with a strict parser (no ``NaN``,
``Infinity``). A number that is not finite becomes ``null``, and the document's ``nulls``
map says why, keyed by the JSON pointer of the value.

Examples
--------
>>> dumps({"rms": float("nan"), "n": 1}, {"rms": "no steps"})
'{"rms": null, "n": 1, "nulls": {"/rms": "no steps"}}'
"""

from __future__ import annotations

import json
import math
from collections.abc import Mapping
from typing import Any

import numpy as np


def _describe(value: float) -> str:
    return "not a number (nan)" if math.isnan(value) else f"not finite ({value})"


def finite(document: Any, reasons: Mapping[str, str] | None = None) -> tuple[Any, dict[str, str]]:
    """``document`` with every non-finite float replaced by None, and the reason of each
    (by JSON pointer): ``reasons[key]`` for a value under the key ``key``, else what the
    value was. Tuples and arrays become lists, numpy scalars Python numbers."""
    reasons = reasons or {}
    nulls: dict[str, str] = {}

    def walk(value: Any, pointer: str, key: str) -> Any:
        if isinstance(value, Mapping):
            return {k: walk(v, f"{pointer}/{k}", str(k)) for k, v in value.items()}
        if isinstance(value, (list, tuple)):
            return [walk(v, f"{pointer}/{i}", key) for i, v in enumerate(value)]
        if isinstance(value, np.ndarray):
            return walk(value.tolist(), pointer, key)
        if isinstance(value, np.generic):
            value = value.item()
        if isinstance(value, float) and not math.isfinite(value):
            nulls[pointer] = reasons.get(key) or _describe(value)
            return None
        return value

    return walk(document, "", ""), nulls


def dumps(document: Mapping[str, Any], reasons: Mapping[str, str] | None = None, **options: Any) -> str:
    """``document`` as strict JSON; a ``nulls`` entry is added when some value became null."""
    clean, nulls = finite(document, reasons)
    if nulls:
        clean["nulls"] = nulls
    return json.dumps(clean, allow_nan=False, **options)
