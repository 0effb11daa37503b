"""A YAML tree <-> the configuration dataclasses, generically from their annotations and the
units of their fields (`screwbench.units`): file keys in, SI values out, and back.

`from_tree` checks every value against its annotation (numbers, integers, strings, booleans,
literals, tuples of fixed length, optional values, nested sections) and names the first
problem by its key path ("controller.stiffness[2]: must be a number, got 'a'"), with the
closest key for an unknown one. `to_tree` writes a dataclass back as the file would: its file
keys, values in the file's units.

A dataclass whose `flat_members()` classmethod names section classes (the controller: the
registered strategies' sections) takes their keys at its own level too; its field `sections`
holds one of each, and a key that two members declare is given to both.
"""

from __future__ import annotations

import dataclasses
import functools
import math
import types
import typing
from typing import Any, Literal

from screwbench.errors import ConfigError, did_you_mean
from screwbench.units import (
    file_fields,
    file_key,
    flat_sections,
    is_derived,
    is_flat,
    to_file,
    to_si,
    unit_of,
)

SHOWN_CHARS = 60  # how much of an offending value a message shows


def shown(value: Any) -> str:
    """`value` for a one-line message: its repr, cut to `SHOWN_CHARS`."""
    text = repr(value)
    return text if len(text) <= SHOWN_CHARS else text[: SHOWN_CHARS - 3] + "..."


@functools.cache
def _hints(cls: type) -> dict[str, object]:
    """The resolved annotations of a dataclass's fields (resolving them is slow: a 450-run sweep
    validates 450 scenarios before it starts)."""
    return typing.get_type_hints(cls)


def from_tree(cls: type, tree: Any, path: str, **derived: Any) -> Any:
    """Build the dataclass `cls` from a mapping of its file keys (values in file units).

    Args:
        cls: a configuration dataclass.
        tree: the mapping from the YAML file.
        path: its key path, for messages ("" at the root).
        derived: values of fields that are not file keys (passed through).

    Raises:
        ConfigError: naming the first key that is unknown or of the wrong type.
    """
    if not isinstance(tree, dict):
        raise ConfigError(path or "<root>", f"must be a mapping, got {type(tree).__name__}")
    keys, hints = dict(file_fields(cls)), _hints(cls)
    flat = flat_sections(cls)
    owned = {key: field for field, section in flat for key in file_fields(section)}
    members = _members(cls)
    readers: dict[str, list[int]] = {}  # a member's key -> the members that declare it
    for i, member in enumerate(members):
        for key, declared in file_fields(member).items():
            keys.setdefault(key, declared)
            readers.setdefault(key, []).append(i)
    kwargs = dict(derived)
    parts: dict[str, dict[str, Any]] = {field.name: {} for field, _ in flat}
    member_parts: list[dict[str, Any]] = [{} for _ in members]
    for key, value in tree.items():
        sub = f"{path}.{key}" if path else str(key)
        f = keys.get(key) if isinstance(key, str) else None
        if f is None:
            guess = did_you_mean(str(key), keys)
            hint = f"; did you mean {guess!r}?" if guess else ""
            raise ConfigError(sub, f"unknown key{hint} (expected one of {', '.join(keys)})")
        if key in owned:  # a flat section's key: that section reads it
            parts[owned[key].name][key] = value
            continue
        if key in readers:  # a member's key: each member that declares it reads it
            for i in readers[key]:
                member_parts[i][key] = value
            continue
        kwargs[f.name] = to_si(_convert(hints[f.name], value, sub), unit_of(f))
    for field, section in flat:
        kwargs[field.name] = from_tree(section, parts[field.name], path)
    if members:
        kwargs["sections"] = tuple(
            from_tree(m, part, path) for m, part in zip(members, member_parts, strict=True)
        )
    return cls(**kwargs)


def _members(cls: type) -> tuple[type, ...]:
    """The section classes whose keys `cls` takes at its level (module docstring)."""
    members = getattr(cls, "flat_members", None)
    return tuple(members()) if members is not None else ()


def _convert(tp: Any, value: Any, path: str) -> Any:
    """`value` checked against (and converted to) the annotation `tp` (file units)."""
    origin = typing.get_origin(tp)
    if dataclasses.is_dataclass(tp):
        return from_tree(typing.cast(type, tp), value, path)
    if origin is Literal:
        choices = typing.get_args(tp)
        if value not in choices:
            guess = did_you_mean(str(value), map(str, choices))
            hint = f"; did you mean {guess!r}?" if guess else ""
            raise ConfigError(
                path, f"must be one of {', '.join(map(str, choices))}, got {shown(value)}{hint}"
            )
        return value
    if origin in (typing.Union, types.UnionType):
        args = typing.get_args(tp)
        if value is None and type(None) in args:
            return None
        (inner,) = [a for a in args if a is not type(None)]
        return _convert(inner, value, path)
    if origin is tuple:
        args = typing.get_args(tp)
        if not isinstance(value, (list, tuple)) or len(value) != len(args):
            raise ConfigError(path, f"must be a list of {len(args)} numbers, got {shown(value)}")
        return tuple(
            _convert(a, v, f"{path}[{i}]") for i, (a, v) in enumerate(zip(args, value, strict=True))
        )
    return _scalar(tp, value, path)


def _scalar(tp: Any, value: Any, path: str) -> Any:
    if tp is float:
        if isinstance(value, bool) or not isinstance(value, (int, float)):
            raise ConfigError(path, f"must be a number, got {shown(value)}")
        if not math.isfinite(value):
            raise ConfigError(path, f"must be finite, got {shown(value)}")
        return float(value)
    if tp is int:
        if isinstance(value, bool) or not isinstance(value, int):
            raise ConfigError(path, f"must be an integer, got {shown(value)}")
        return value
    if tp is bool:
        if not isinstance(value, bool):
            raise ConfigError(path, f"must be true or false, got {shown(value)}")
        return value
    if tp is str:
        if not isinstance(value, str):
            raise ConfigError(path, f"must be a string, got {shown(value)}")
        return value
    raise TypeError(f"unsupported annotation {tp!r} at {path}")  # a bug, not bad input


def to_tree(config: Any) -> dict[str, Any]:
    """A configuration dataclass as its file would write it: file keys, file units (nested
    sections as mappings, tuples as lists)."""
    out: dict[str, Any] = {}
    for f in dataclasses.fields(config):
        if is_derived(f):
            continue
        value = getattr(config, f.name)
        if is_flat(f):
            out.update(to_tree(value))
        elif dataclasses.is_dataclass(value):
            out[file_key(f)] = to_tree(value)
        else:
            out[file_key(f)] = to_file(value, unit_of(f))
    if _members(type(config)):
        for section in config.sections:  # a key two members declare: the first's value
            for key, value in to_tree(section).items():
                out.setdefault(key, value)
    return out
