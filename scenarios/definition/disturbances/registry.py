"""The disturbance kinds by name: a new kind is a module with a ``StreamSettings`` subclass
and one line here."""

from __future__ import annotations

from moving_slide.errors import BadInput
from scenarios.definition.disturbances.anisotropic import AnisotropicStream
from scenarios.definition.disturbances.streams import StreamSettings
from scenarios.definition.disturbances.white import WhiteStream
from scenarios.definition.disturbances.worst_case import WorstCaseStream
from scenarios.definition.tables import did_you_mean

KINDS: dict[str, type[StreamSettings]] = {
    "white": WhiteStream,
    "anisotropic": AnisotropicStream,
    "worst-case": WorstCaseStream,
}


def stream_class(table: object, where: str) -> type[StreamSettings]:
    """The settings class of a stream's TOML table, chosen by its ``kind`` (default white)."""
    kind = table.get("kind", "white") if isinstance(table, dict) else "white"
    if not isinstance(kind, str) or kind not in KINDS:  # (a list is no kind, and unhashable)
        raise BadInput(f"{where}.kind: unknown kind {kind!r}{did_you_mean(str(kind), KINDS)}; "
                       f"allowed: {', '.join(KINDS)}")
    return KINDS[kind]
