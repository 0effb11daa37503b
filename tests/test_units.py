"""Parameters declared once (`screwbench.units`): file keys and units from the field, SI inside,
the file's value back as written, bounds named by key and shown in the file's unit."""

from __future__ import annotations

import dataclasses
import math

import pytest

from screwbench.errors import ConfigError
from screwbench.scenario.conversion import from_tree, to_tree
from screwbench.units import check_bounds, derived, file_fields, param


@dataclasses.dataclass(frozen=True, kw_only=True)
class _Part:
    length_m: float = param(12.5, "mm", gt=0)
    angle_rad: float = param(45.0, "deg", ge=0, lt=90)
    speed_m_s: float = param(2.0, "mm/s")
    period_s: float | None = param(None, "ms", gt=0)
    gain: tuple[float, float] = param((0.006, 0.003), ("mm/N", "deg/(N m)"), ge=0)
    count: int = param(3, ge=1)
    seed: int = derived(0)


def test_a_field_says_its_file_key_and_the_value_is_si():
    assert list(file_fields(_Part)) == [
        "length_mm", "angle_deg", "speed_mm_s", "period_ms", "gain", "count"
    ]  # fmt: skip
    part = _Part()
    assert part.length_m == 12.5e-3 and part.speed_m_s == 2e-3
    assert part.angle_rad == math.radians(45.0)  # bit for bit
    assert part.gain == (0.006e-3, math.radians(0.003))


def test_a_tree_converts_in_and_back_as_written():
    tree = {"length_mm": 29.96, "angle_deg": 0.1, "period_ms": 12, "gain": [0.01, 0.002]}
    part = from_tree(_Part, tree, "part", seed=7)
    assert part.length_m == 29.96 * 1e-3 and part.period_s == 12 * 1e-3 and part.seed == 7
    back = to_tree(part)
    assert back["length_mm"] == 29.96 and back["angle_deg"] == 0.1 and back["gain"] == [0.01, 0.002]
    assert "seed" not in back  # derived: not a file key
    assert from_tree(_Part, back, "part", seed=7) == part


@pytest.mark.parametrize(
    "tree,key,problem",
    [
        ({"length_mm": -1}, "part.length_mm", "must be > 0, got -1"),
        ({"angle_deg": 90}, "part.angle_deg", "must be >= 0 and < 90, got 90"),
        ({"gain": [0.1, -0.5]}, "part.gain[1]", "must be >= 0, got -0.5"),
        ({"count": 0}, "part.count", "must be >= 1, got 0"),
    ],
)
def test_bounds_are_named_by_file_key_in_file_units(tree, key, problem):
    part = from_tree(_Part, tree, "part")
    with pytest.raises(ConfigError) as err:
        check_bounds(part, "part")
    assert err.value.param == key and err.value.problem == problem


def test_a_wrong_type_or_key_names_the_path():
    with pytest.raises(ConfigError, match=r"part\.count: must be an integer, got 1\.5"):
        from_tree(_Part, {"count": 1.5}, "part")
    with pytest.raises(ConfigError, match="did you mean 'length_mm'"):
        from_tree(_Part, {"length_m": 1}, "part")


@dataclasses.dataclass(frozen=True, kw_only=True)
class _Holder:
    part: _Part = param(factory=_Part, flat=True)
    extra_m: float = param(1.0, "mm", gt=0)


def test_a_flat_section_writes_its_keys_at_the_level_of_its_holder():
    # An experiment's section carries the cell part it configures, its keys beside its own.
    holder = from_tree(_Holder, {"length_mm": 3.0, "extra_mm": 2.0}, "fit")
    assert holder.part.length_m == 3.0e-3 and holder.extra_m == 2.0e-3
    assert to_tree(holder) == {**to_tree(holder.part), "extra_mm": 2.0}
    with pytest.raises(ConfigError) as err:
        check_bounds(from_tree(_Holder, {"count": 0}, "fit"), "fit")
    assert err.value.param == "fit.count"  # no key of its own
    with pytest.raises(ConfigError, match="fit.part: unknown key"):
        from_tree(_Holder, {"part": {}}, "fit")


def test_whole_steps_counts_only_exact_multiples():
    from screwbench.units import whole_steps

    assert whole_steps(12e-3, 0.5e-3) == 24 and whole_steps(0.5e-3, 0.125e-3) == 4
    assert whole_steps(12e-3, 0.1e-3) == 120  # (0.1 is not exact in binary)
    assert whole_steps(0.5e-3, 0.3e-3) == 0 and whole_steps(0.1e-3, 0.5e-3) == 0
    assert whole_steps(1e-3, 0.0) == 0
