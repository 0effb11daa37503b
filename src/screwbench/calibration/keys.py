"""What a calibration fits: scenario keys (`FitKey`, from `--fit KEY[=LO:HI]`), their bounds and
finite-difference steps, and the overrides that put a vector of values into a scenario.

A key is any scalar scenario key in its file's unit (`cell.friction`,
`misalignment.hole_tilt_deg`), or one component of a vector key (`sensor.bias_n[2]`: the z
force bias). The fit works in each key's bounds scaled to [0, 1] (`FitKey.scaled`), so a
friction coefficient and a tilt in degrees take steps of the same relative size.
"""

from __future__ import annotations

from collections.abc import Sequence
from dataclasses import dataclass
from typing import Any

from screwbench.errors import ConfigError, did_you_mean
from screwbench.json_types import JsonObject
from screwbench.scenario.calibrated import KEY_PATTERN

# The keys a log can determine when none are named (the list: friction, its
# anisotropy, the hole's tilt and azimuth, its offset, the sensor's force bias), with bounds
# CHOSEN to span what a real cell has (docs/cell_parameters.md: dry metal pairs 0.05-0.6, the
# anisotropy key's own bounds, a fixture error below 2 deg and 0.3 mm, a tare error of a few N).
DEFAULT_FIT: tuple[tuple[str, float, float], ...] = (
    ("cell.friction", 0.02, 0.8),
    ("cell.friction_anisotropy", 0.5, 2.0),
    ("misalignment.hole_tilt_deg", 0.0, 2.0),
    ("misalignment.hole_tilt_azimuth_deg", -180.0, 180.0),
    ("misalignment.hole_offset_mm[0]", -0.3, 0.3),
    ("misalignment.hole_offset_mm[1]", -0.3, 0.3),
    ("sensor.bias_n[0]", -3.0, 3.0),
    ("sensor.bias_n[1]", -3.0, 3.0),
    ("sensor.bias_n[2]", -3.0, 3.0),
)
DEFAULT_BOUNDS = {key: (lo, hi) for key, lo, hi in DEFAULT_FIT}


@dataclass(frozen=True, kw_only=True)
class FitKey:
    """One fitted scalar: a scenario key (or a component of one) within bounds.

    Attributes:
        key: the dotted scenario key in its file's unit (`misalignment.hole_tilt_deg`).
        index: the component of a vector key, or None.
        lo, hi: the bounds (the key's file unit).
        initial: the scenario's value, where the fit starts (clipped into the bounds).
    """

    key: str
    index: int | None
    lo: float
    hi: float
    initial: float

    @property
    def name(self) -> str:
        """The key as `--fit` writes it (`sensor.bias_n[2]`)."""
        return self.key if self.index is None else f"{self.key}[{self.index}]"

    @property
    def span(self) -> float:
        return self.hi - self.lo

    def scaled(self, value: float) -> float:
        """`value` in [0, 1] of the bounds (what the fit steps in)."""
        return (value - self.lo) / self.span

    def unscaled(self, z: float) -> float:
        return self.lo + z * self.span


def parse_fit(specs: Sequence[str] | None, tree: JsonObject) -> list[FitKey]:
    """The fitted keys from `--fit` specs (`KEY` or `KEY=LO:HI`; None: `DEFAULT_FIT`).

    Args:
        specs: the `--fit` values.
        tree: the resolved scenario as file data (`Scenario.to_dict()`), for the initial values.

    Raises:
        ConfigError: a malformed spec, a key that is not in the scenario or not a number, bounds
            not lo < hi, a key given twice, or a key without default bounds given none.
    """
    if specs is None:
        specs = [f"{key}={lo:g}:{hi:g}" for key, lo, hi in DEFAULT_FIT]
    keys: list[FitKey] = []
    for spec in specs:
        name, sep, bounds = spec.partition("=")
        match = KEY_PATTERN.match(name.strip())
        if match is None:
            raise ConfigError("--fit", f"expected KEY or KEY[i] with =LO:HI, got {spec!r}")
        key, index = match.group(1), None if match.group(2) is None else int(match.group(2))
        initial = _value(tree, key, index, spec)
        if sep:
            lo, hi = _bounds(bounds, spec)
        elif name.strip() in DEFAULT_BOUNDS:
            lo, hi = DEFAULT_BOUNDS[name.strip()]
        else:
            raise ConfigError("--fit", f"{name.strip()} has no default bounds: give {name}=LO:HI")
        fit = FitKey(key=key, index=index, lo=lo, hi=hi, initial=min(max(initial, lo), hi))
        if any(k.name == fit.name for k in keys):
            raise ConfigError("--fit", f"{fit.name} is given twice")
        keys.append(fit)
    if not keys:
        raise ConfigError("--fit", "no key to fit")
    return keys


def overrides(keys: Sequence[FitKey], values: Sequence[float], tree: JsonObject) -> list[str]:
    """`key=value` overrides that set `values` (one per key) in a scenario whose file data is
    `tree`: a vector key is written whole, its other components as the scenario has them."""
    vectors: dict[str, list[float]] = {}
    out: dict[str, str] = {}
    for fit, value in zip(keys, values, strict=True):
        if fit.index is None:
            out[fit.key] = f"{fit.key}={float(value)!r}"
        else:
            vector = vectors.setdefault(fit.key, [float(v) for v in _lookup(tree, fit.key)])
            vector[fit.index] = float(value)
            out[fit.key] = f"{fit.key}=[{', '.join(repr(v) for v in vector)}]"
    return list(out.values())


def _bounds(text: str, spec: str) -> tuple[float, float]:
    lo_text, colon, hi_text = text.partition(":")
    try:
        lo, hi = float(lo_text), float(hi_text)
    except ValueError:
        colon = ""
    if not colon:
        raise ConfigError("--fit", f"bounds must be LO:HI (numbers), got {spec!r}")
    if not lo < hi:
        raise ConfigError("--fit", f"bounds must have LO < HI, got {spec!r}")
    return lo, hi


def _lookup(tree: JsonObject, key: str) -> Any:
    node: Any = tree
    for part in key.split("."):
        if not isinstance(node, dict) or part not in node:
            guess = did_you_mean(part, node) if isinstance(node, dict) else None
            hint = f"; did you mean {guess!r}?" if guess else ""
            raise ConfigError("--fit", f"{key} is not a key of the scenario{hint}")
        node = node[part]
    return node


def _value(tree: JsonObject, key: str, index: int | None, spec: str) -> float:
    value = _lookup(tree, key)
    if index is not None:
        if not isinstance(value, list | tuple) or index >= len(value):
            raise ConfigError("--fit", f"{key} has no component [{index}] ({spec!r})")
        value = value[index]
    elif isinstance(value, list | tuple):
        raise ConfigError("--fit", f"{key} is a vector: name a component, {key}[0]")
    if isinstance(value, bool) or not isinstance(value, int | float):
        raise ConfigError("--fit", f"{key} is not a number ({value!r}): it cannot be fitted")
    return float(value)
