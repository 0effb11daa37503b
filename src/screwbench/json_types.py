"""JSON data as types: what `json.loads` returns and `json.dumps` takes (summary.json, a
sweep's rows, comparison.json), spelled once.

`JsonValue` is recursive: a reader narrows it (`isinstance`) or converts it at the edge where it
becomes a field (`sim.summary.RunSummary.from_json_dict`).
"""

from __future__ import annotations

from collections.abc import Mapping, Sequence
from typing import TypeAlias

JsonScalar: TypeAlias = str | int | float | bool | None
JsonValue: TypeAlias = JsonScalar | list["JsonValue"] | dict[str, "JsonValue"]
JsonObject: TypeAlias = dict[str, JsonValue]
JsonMapping: TypeAlias = Mapping[str, JsonValue]  # a read-only view of a JSON object
# What may be written as JSON (`json.dumps`): the read-only, covariant spelling, so that a
# `dict[str, list[float]]` is one (a `JsonObject` holds exactly `JsonValue`s).
JsonLike: TypeAlias = (
    str | int | float | bool | None | Sequence["JsonLike"] | Mapping[str, "JsonLike"]
)
JsonLikeObject: TypeAlias = Mapping[str, JsonLike]


def as_object(value: JsonValue, what: str) -> JsonObject:
    """`value` as a JSON object; TypeError naming `what` if it is not one."""
    if not isinstance(value, dict):
        raise TypeError(f"{what}: a JSON object expected, not {type(value).__name__}")
    return value


def as_float(value: JsonValue, what: str) -> float:
    """`value` as a number (an int widened); TypeError naming `what` if it is not one."""
    if isinstance(value, bool) or not isinstance(value, int | float):
        raise TypeError(f"{what}: a number expected, not {type(value).__name__}")
    return float(value)


def as_optional_float(value: JsonValue, what: str) -> float | None:
    """`value` as a number, or None for null."""
    return None if value is None else as_float(value, what)
