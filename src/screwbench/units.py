"""Parameters declared once: SI fields that carry the unit a scenario file writes them in.

A configuration field is declared with `param(default, unit, ...)`: its name and value are SI
(`peg_diameter_m`, 0.02996), its metadata says how a scenario file writes it (`unit="mm"`:
the key `peg_diameter_mm`, the value 29.96) and which values are allowed (`gt`, `ge`, `lt`,
`le`, stated in the file's unit). `screwbench.scenario.conversion` reads a YAML tree into the
dataclasses and writes them back through this metadata alone, and `check_bounds` checks every
declared bound with a message in the file's key and unit: a new parameter is one field.

A file key is the field name with its SI suffix replaced by the unit's (`UNITS`): `_m` ->
`_mm`, `_rad` -> `_deg`, `_s` -> `_ms`, `_m_s` -> `_mm_s`, `_pa` -> `_mpa`. A vector field
(the admittance's K_e) gives one unit per component and keeps its name. A field marked
`derived()` is not a file key: the scenario fills it from its other sections.
"""

from __future__ import annotations

import dataclasses
import math
from collections.abc import Sequence
from dataclasses import dataclass
from typing import Any

from screwbench.errors import ConfigError


@dataclass(frozen=True)
class Unit:
    """How a file unit maps to SI: value_si = value_file * scale; suffixes of the names."""

    file_suffix: str
    si_suffix: str
    scale: float


UNITS: dict[str, Unit] = {
    "mm": Unit("_mm", "_m", 1e-3),
    "um": Unit("_um", "_m", 1e-6),
    "mm/s": Unit("_mm_s", "_m_s", 1e-3),
    "ms": Unit("_ms", "_s", 1e-3),
    # x * (pi / 180) is math.radians(x), bit for bit
    "deg": Unit("_deg", "_rad", math.pi / 180.0),
    "MPa": Unit("_mpa", "_pa", 1e6),
    "GPa": Unit("_gpa", "_pa", 1e9),
}
# Units that only name what a number means (SI already, or a ratio): no conversion.
PLAIN_UNITS = ("", "N", "N m", "kg", "s", "Hz", "N/s", "N m/s", "kg/m^3", "1", "N/m")
# Per-component units of a vector without a suffix (K_e: mm/N and deg/(N m) per step).
COMPONENT_SCALES = {"mm/N": 1e-3, "deg/(N m)": math.pi / 180.0, "mm s/N": 1e-3,
                    "deg s/(N m)": math.pi / 180.0}  # fmt: skip

_META = "screwbench"  # the key of this module's metadata in a dataclass field's metadata
FILE_DIGITS = 12  # significant digits of a value converted back to the file's unit


def param(
    default: Any = dataclasses.MISSING,
    unit: str | Sequence[str] = "",
    *,
    gt: float | None = None,
    ge: float | None = None,
    lt: float | None = None,
    le: float | None = None,
    factory: Any = dataclasses.MISSING,
    flat: bool = False,
) -> Any:
    """A configuration field (module docstring): `default` in the file's `unit`, stored in SI.

    Args:
        default: the default as a scenario file writes it (None, a number or a tuple).
        unit: a key of `UNITS`, a plain unit (no conversion), or one unit per component of a
            vector (`COMPONENT_SCALES`).
        gt, ge, lt, le: bounds in the file's unit, checked by `check_bounds` (every component
            of a vector; None is always allowed where the type allows it).
        factory: a default factory instead of a default (nested sections).
        flat: a nested section whose keys the file writes at this level (no key of its own:
            an experiment's section that carries the cell part it configures).
    """
    meta = {_META: {"unit": unit, "bounds": (gt, ge, lt, le), "flat": flat}}
    if factory is not dataclasses.MISSING:
        return dataclasses.field(default_factory=factory, metadata=meta)
    return dataclasses.field(default=to_si(default, unit), metadata=meta)


def derived(
    default: Any = dataclasses.MISSING, *, factory: Any = dataclasses.MISSING, compare: bool = True
) -> Any:
    """A field that is not a file key: set from the scenario's other sections (a run's seed,
    the drawn fixture error, the experiment's fixture)."""
    meta = {_META: {"derived": True}}
    if factory is not dataclasses.MISSING:
        return dataclasses.field(default_factory=factory, metadata=meta, compare=compare)
    return dataclasses.field(default=default, metadata=meta, compare=compare)


def is_derived(f: dataclasses.Field) -> bool:
    return bool(f.metadata.get(_META, {}).get("derived")) or not f.init


def unit_of(f: dataclasses.Field) -> str | tuple[str, ...]:
    unit = f.metadata.get(_META, {}).get("unit", "")
    return unit if isinstance(unit, str) else tuple(unit)


def file_key(f: dataclasses.Field) -> str:
    """The key a scenario file gives the field `f` (module docstring)."""
    unit = unit_of(f)
    if isinstance(unit, str) and unit in UNITS:
        u = UNITS[unit]
        if not f.name.endswith(u.si_suffix):  # a bug in a declaration, not bad input
            raise TypeError(f"field {f.name} in {unit} must end with {u.si_suffix}")
        return f.name[: -len(u.si_suffix)] + u.file_suffix
    return f.name


def is_flat(f: dataclasses.Field) -> bool:
    return bool(f.metadata.get(_META, {}).get("flat"))


def file_fields(cls: type) -> dict[str, dataclasses.Field]:
    """The file keys of a dataclass and their fields, in declaration order (derived left out;
    a flat section's keys at this level, `flat_sections` says whose)."""
    out: dict[str, dataclasses.Field] = {}
    for f in dataclasses.fields(cls):
        if is_derived(f):
            continue
        if is_flat(f):
            out.update(file_fields(_section_type(cls, f)))
        else:
            out[file_key(f)] = f
    return out


def flat_sections(cls: type) -> list[tuple[dataclasses.Field, type]]:
    """The flat sections of a dataclass: (field, its dataclass type)."""
    return [(f, _section_type(cls, f)) for f in dataclasses.fields(cls) if is_flat(f)]


def _section_type(cls: type, f: dataclasses.Field) -> type:
    import typing

    return typing.get_type_hints(cls)[f.name]


def _scales(unit: str | Sequence[str], n: int | None) -> list[float] | float:
    if isinstance(unit, str):
        if unit in UNITS:
            return UNITS[unit].scale
        if unit in PLAIN_UNITS:
            return 1.0
        raise TypeError(f"unknown unit {unit!r}")
    return [COMPONENT_SCALES.get(u, 1.0) for u in unit]


def to_si(value: Any, unit: str | Sequence[str]) -> Any:
    """A value in the file's unit (number, tuple of numbers, None) -> SI."""
    if value is None or value is dataclasses.MISSING:
        return value
    scales = _scales(unit, None)
    if isinstance(value, (tuple, list)):
        per = scales if isinstance(scales, list) else [scales] * len(value)
        return tuple(_mul(v, s) for v, s in zip(value, per, strict=True))
    if isinstance(scales, list):
        raise TypeError("a per-component unit needs a vector")
    return _mul(value, scales)


def _mul(value: Any, scale: float) -> Any:
    if scale == 1.0 or isinstance(value, bool) or not isinstance(value, (int, float)):
        return value
    return value * scale


def to_file(value: Any, unit: str | Sequence[str]) -> Any:
    """An SI value -> the file's unit, to `FILE_DIGITS` significant digits (so that a value
    written in the file comes back as written: 0.02996 m -> 29.96 mm, not 29.959999999999997)."""
    if value is None:
        return None
    scales = _scales(unit, None)
    if isinstance(value, (tuple, list)):
        per = scales if isinstance(scales, list) else [scales] * len(value)
        return [_div(v, s) for v, s in zip(value, per, strict=True)]
    if isinstance(scales, list):
        raise TypeError("a per-component unit needs a vector")
    return _div(value, scales)


def _div(value: Any, scale: float) -> Any:
    if scale == 1.0 or isinstance(value, bool) or not isinstance(value, (int, float)):
        return value
    return float(f"{value / scale:.{FILE_DIGITS}g}")


def declared_bounds(f: dataclasses.Field) -> tuple[float | None, ...]:
    """The bounds (gt, ge, lt, le) a field declares, in the file's unit (None: not given)."""
    return tuple(f.metadata.get(_META, {}).get("bounds", (None,) * 4))


def check_bounds(config: Any, prefix: str) -> None:
    """Check every declared bound of the dataclass `config` (nested sections included).

    Raises:
        ConfigError: the first value out of its bounds, named by its file key and shown in the
            file's unit ("controller.insertion_speed_mm_s: must be > 0, got -1").
    """
    for f in dataclasses.fields(config):
        if is_derived(f):
            continue
        value = getattr(config, f.name)
        if is_flat(f):
            check_bounds(value, prefix)
            continue
        key = file_key(f)
        if dataclasses.is_dataclass(value):
            check_bounds(value, f"{prefix}.{key}")
            continue
        gt, ge, lt, le = declared_bounds(f)
        if value is None or (gt, ge, lt, le) == (None,) * 4:
            continue
        shown = to_file(value, unit_of(f))
        items = shown if isinstance(shown, list) else [shown]
        for i, v in enumerate(items):
            where = f"{prefix}.{key}" + (f"[{i}]" if isinstance(shown, list) else "")
            problem = _out_of_bounds(v, gt, ge, lt, le)
            if problem:
                raise ConfigError(where, f"{problem}, got {_num(v)}")


def _out_of_bounds(v: float, gt, ge, lt, le) -> str:
    parts = []
    if gt is not None:
        parts.append(f"> {_num(gt)}")
    if ge is not None:
        parts.append(f">= {_num(ge)}")
    if lt is not None:
        parts.append(f"< {_num(lt)}")
    if le is not None:
        parts.append(f"<= {_num(le)}")
    ok = (
        (gt is None or v > gt)
        and (ge is None or v >= ge)
        and (lt is None or v < lt)
        and (le is None or v <= le)
    )
    return "" if ok else "must be " + " and ".join(parts)


def _num(value: float) -> str:
    """A bound or a value for a message: 12 significant digits, no trailing zeros."""
    return f"{value:.12g}"


def whole_steps(span: float, step: float) -> int:
    """How many `step`s make `span` (a control period of MuJoCo steps, a step of finer ones):
    n >= 1 when span = n step to 1e-9 of span, else 0."""
    if not step > 0:
        return 0
    n = round(span / step)
    return n if n >= 1 and abs(n * step - span) <= 1e-9 * span else 0
