"""The summary of a run (summary.json) as a typed record: `RunSummary`, with one subclass per
kind of run (`InsertionSummary`: the window means, extremes, speed, loop gain and the window's
point of the jamming diagram, Eq. 21-24; `PointContactSummary`: the bench of Eq. 40), and
`summarize_insertion` that measures an insertion's table.

A summary is written as JSON by `RunSummary.to_json_dict` (its fields in declaration order, the
same keys and order summary.json always had) and read back by `RunSummary.from_json_dict`,
which also reads the summary.json of older versions: a key the class does not declare is kept
in `extra` (and written back, after the class's own keys), a field the file lacks takes its
default (None: "not recorded"). An experiment's own numbers that no class declares (the
interference fit's f_a, M_t, h_W: `experiments.interference`) go in `extra` too
(`with_extra`).
"""

from __future__ import annotations

import dataclasses
from collections.abc import Callable, Mapping
from dataclasses import dataclass, field
from typing import Any, ClassVar, TypeVar

import numpy as np

from screwbench.json_types import JsonMapping, JsonObject, JsonValue, as_float, as_object
from screwbench.sim.columns import (
    CONTACT_NORMAL,
    DEPTH,
    DTHZ,
    FORCE,
    FX,
    FY,
    FZ,
    GRIP_SLIP,
    MZ,
    PENETRATION,
    TIME,
    WRENCH,
    Q,
)

_S = TypeVar("_S", bound="RunSummary")

# How a field is written (field metadata "json"): a nested record spread into the summary's
# own keys, the extra keys themselves, or left out while None (a key the file may lack).
_FLAT, _EXTRA, _OMIT_NONE = "flatten", "extra", "omit_none"


def _strings(value: JsonValue) -> tuple[str, ...]:
    if not isinstance(value, list) or not all(isinstance(v, str) for v in value):
        raise TypeError(f"a list of strings expected, not {value!r}")
    return tuple(str(v) for v in value)


def _string_map(value: JsonValue) -> Mapping[str, str]:
    tree = as_object(value, "a string map")
    return {k: str(v) for k, v in tree.items()}


def _flat(record: type[_Record]) -> Any:
    """A field holding a nested `record` whose keys are the summary's own (None: absent)."""
    return field(default=None, metadata={"json": _FLAT, "record": record})


def _omit_none(load: Callable[[JsonValue], object] | None = None) -> Any:
    """A field left out of the file while None (a key only some runs have)."""
    return field(default=None, metadata={"json": _OMIT_NONE, "load": load})


def _loaded(load: Callable[[JsonValue], object]) -> Any:
    """A field read from JSON through `load` (None when the file lacks it or has null)."""
    return field(default=None, metadata={"load": load})


def _to_json(value: object) -> JsonValue:
    """A field's value as JSON data (tuples as lists, mappings and records as objects)."""
    if isinstance(value, _Record):
        return value.to_json_dict()
    if isinstance(value, tuple | list):
        return [_to_json(v) for v in value]
    if isinstance(value, Mapping):
        return {str(k): _to_json(v) for k, v in value.items()}
    if value is None or isinstance(value, str | int | float | bool):
        return value
    raise TypeError(f"not JSON data: {value!r}")  # a bug: a field of another type


class _Record:
    """A frozen dataclass written to and read from JSON field by field (module docstring)."""

    @classmethod
    def json_keys(cls) -> frozenset[str]:
        """The keys this record writes (a flattened record's keys are its fields')."""
        keys: set[str] = set()
        for f in dataclasses.fields(cls):  # type: ignore[arg-type]
            how = f.metadata.get("json")
            if how == _FLAT:
                keys |= f.metadata["record"].json_keys()
            elif how != _EXTRA:
                keys.add(f.name)
        return frozenset(keys)

    def to_json_dict(self) -> JsonObject:
        """The record as a JSON object, keys in field order (flattened records spread in)."""
        out: JsonObject = {}
        for f in dataclasses.fields(self):  # type: ignore[arg-type]
            value = getattr(self, f.name)
            how = f.metadata.get("json")
            if how == _EXTRA:
                out.update({k: _to_json(v) for k, v in value.items()})
            elif how == _FLAT:
                if value is not None:
                    out.update(value.to_json_dict())
            elif not (how == _OMIT_NONE and value is None):
                out[f.name] = _to_json(value)
        return out

    @classmethod
    def _fields_from(cls, data: JsonMapping) -> dict[str, Any]:
        """The constructor's arguments from a JSON object: each declared key the object has
        (through the field's `load`), each flattened record whose keys it has, and (if the
        class has an `extra` field) every other key, in the object's order."""
        known = cls.json_keys()
        kwargs: dict[str, Any] = {}
        for f in dataclasses.fields(cls):  # type: ignore[arg-type]
            how = f.metadata.get("json")
            if how == _EXTRA:
                kwargs[f.name] = {k: v for k, v in data.items() if k not in known}
            elif how == _FLAT:
                record = f.metadata["record"]
                if any(k in data for k in record.json_keys()):
                    kwargs[f.name] = record.from_json_dict(data)
            elif f.name in data:
                load = f.metadata.get("load")
                value = data[f.name]
                kwargs[f.name] = value if load is None or value is None else load(value)
        return kwargs

    @classmethod
    def from_json_dict(cls, data: JsonMapping) -> Any:
        """The record from a JSON object (`_fields_from`)."""
        return cls(**cls._fields_from(data))


@dataclass(frozen=True, kw_only=True)
class JammingPoint(_Record):
    """The window's wrench as a point of the jamming diagram (Eq. 21-24, `jamming_point`)."""

    fx_over_fz: float
    my_over_rfz: float
    depth_from_mouth_mm: float

    @classmethod
    def from_json_dict(cls, data: JsonMapping) -> JammingPoint:
        return cls(
            fx_over_fz=as_float(data["fx_over_fz"], "fx_over_fz"),
            my_over_rfz=as_float(data["my_over_rfz"], "my_over_rfz"),
            depth_from_mouth_mm=as_float(data["depth_from_mouth_mm"], "depth_from_mouth_mm"),
        )


def _jamming_point(value: JsonValue) -> JammingPoint:
    return JammingPoint.from_json_dict(as_object(value, "jamming_point"))


@dataclass(frozen=True, kw_only=True)
class Refinement(_Record):
    """What the step's error control refined (`cell.error_control.ErrorControl.summary`)."""

    refined_periods: int = 0
    tripped_periods: int = 0
    periods_by_halvings: tuple[int, ...] = field(
        default=(), metadata={"load": lambda v: tuple(int(as_float(x, "halvings")) for x in v)}
    )
    refined_depth_range_mm: tuple[float, float] | None = field(
        default=None, metadata={"load": lambda v: tuple(as_float(x, "depth range") for x in v)}
    )
    unresolved_periods: int = 0
    stalled_periods: int = 0
    # periods ending with a contact deeper than the limit, settled at rest under its load
    loaded_periods: int = 0

    @classmethod
    def from_json_dict(cls, data: JsonMapping) -> Refinement:
        return cls(**cls._fields_from(data))

    @classmethod
    def of(cls, record: Mapping[str, object]) -> Refinement:
        """From `ErrorControl.summary()`'s mapping."""
        return cls.from_json_dict({k: _to_json(v) for k, v in record.items()})


@dataclass(frozen=True, kw_only=True)
class RunChecks(_Record):
    """What `experiments.run_scenario` adds to every summary: whether the run is inside the
    model's validity (`sim.validity`), the scenario's notes, the run's fingerprint and the
    versions that computed it (`screwbench.provenance`), MuJoCo's warnings."""

    mujoco_warnings: tuple[str, ...] = field(default=(), metadata={"load": _strings})
    valid: bool = True
    warnings: tuple[str, ...] = field(default=(), metadata={"load": _strings})
    invalid_reasons: tuple[str, ...] = field(default=(), metadata={"load": _strings})
    notes: tuple[str, ...] = field(default=(), metadata={"load": _strings})
    fingerprint: Mapping[str, str] = field(default_factory=dict, metadata={"load": _string_map})
    versions: Mapping[str, str] = field(default_factory=dict, metadata={"load": _string_map})

    @classmethod
    def from_json_dict(cls, data: JsonMapping) -> RunChecks:
        return cls(**cls._fields_from(data))


class RunSummary(_Record):
    """A run's summary.json as fields (module docstring): what every kind of run has. A
    subclass is a frozen keyword-only dataclass declaring these and its own fields, in the
    order of its file."""

    status: str
    reason: str
    scenario: JsonObject
    sim_time_s: float
    wall_time_s: float
    realtime_factor: float | None
    max_abs_force_n: float
    max_abs_mz_nm: float
    max_penetration_mm: float
    extra: Mapping[str, JsonValue]
    checks: RunChecks | None

    @classmethod
    def from_json_dict(cls, data: JsonMapping) -> RunSummary:
        """A summary from summary.json's object: `RunSummary.from_json_dict` picks the class by
        the scenario's experiment (`summary_class`).

        Raises:
            ValueError: not a run's summary (no scenario or status).
        """
        if "scenario" not in data or "status" not in data:
            raise ValueError("not a run's summary (no scenario or status)")
        target = summary_class(data) if cls is RunSummary else cls
        summary: RunSummary = target(**target._fields_from(data))
        return summary

    @property
    def experiment(self) -> str:
        """The experiment that ran (the scenario's; "clearance" in the oldest files)."""
        return str(self.scenario.get("experiment", "clearance"))

    @property
    def is_valid(self) -> bool:
        """Whether the run may enter a result: valid, or never checked (`RunChecks`)."""
        return self.checks is None or self.checks.valid

    @property
    def invalid_reasons(self) -> tuple[str, ...]:
        """Why the run is not valid (none when valid or never checked)."""
        return () if self.checks is None else self.checks.invalid_reasons

    @property
    def warnings(self) -> tuple[str, ...]:
        """The run's warnings, the invalid reasons first (none if never checked)."""
        return () if self.checks is None else self.checks.warnings

    def with_extra(self: _S, extra: Mapping[str, object]) -> _S:
        """The summary with more of its experiment's own numbers (`extra`, after its own).

        Raises:
            ValueError: a key the summary declares (it would be written twice).
        """
        clash = sorted(set(extra) & self.json_keys())
        if clash:
            raise ValueError(f"extra summary keys {clash} are fields of {type(self).__name__}")
        merged = {**self.extra, **{k: _to_json(v) for k, v in extra.items()}}
        return dataclasses.replace(self, extra=merged)  # type: ignore[type-var]

    def with_checks(self: _S, checks: RunChecks) -> _S:
        """The summary with what `experiments.run_scenario` adds (`RunChecks`)."""
        return dataclasses.replace(self, checks=checks)  # type: ignore[type-var]


@dataclass(frozen=True, kw_only=True)
class InsertionSummary(RunSummary):
    """The summary of an insertion run (clearance and interference fits): the window means
    (`run.window_mm`), the extremes, the speed, the loop gain, the jamming point, what the run
    built (the hole's pose error, the diameters) and what stepping it cost."""

    status: str
    reason: str = ""
    depth_reached_mm: float | None = None
    mean_fz_window_n: float | None = None
    mean_abs_fx_window_n: float | None = None
    mean_abs_fy_window_n: float | None = None
    mean_abs_mz_window_nm: float | None = None
    # MuJoCo's contact normal forces, summed (not a sensor reading): the ablation of the
    # normal-force change under the screw divides by it (docs/experiments.md).
    mean_contact_normal_window_n: float | None = None
    mean_abs_force_window_n: float | None = None
    window_samples: int = 0
    max_abs_force_n: float = 0.0
    # the chamfer crossing: from the mouth to 1 mm into the bore (the tip's stage)
    max_force_chamfer_n: float | None = None
    max_abs_mz_nm: float = 0.0
    # the peg turning in the fingers (the grasp at its friction torque): a result
    grip_slip_deg: float = 0.0
    max_abs_grip_slip_deg: float = 0.0
    max_penetration_mm: float = 0.0
    max_penetration_depth_mm: float | None = None
    max_penetration_window_mm: float | None = None
    # Eq. 42 strokes apart: F_z while the peg turns positive / negative (None if it never
    # turns that way in the window): their difference is the stroke asymmetry.
    mean_fz_window_turning_pos_n: float | None = None
    mean_fz_window_turning_neg_n: float | None = None
    reversing_share: float | None = None
    mean_fz_window_not_reversing_n: float | None = None
    insertion_speed_mm_s: float | None = None
    sim_time_s: float = 0.0
    wall_time_s: float = 0.0
    realtime_factor: float | None = None
    loop_gain_max: float | None = None
    jamming_point: JammingPoint | None = _loaded(_jamming_point)
    hole_pose_error: JsonObject | None = None
    hole_diameter_mm: float | None = None
    peg_diameter_mm: float | None = None
    scenario: JsonObject
    mj_step_time_s: float | None = None
    periods_repeated: int = 0
    mj_steps: int = 0
    refinement: Refinement | None = _flat(Refinement)
    extra: Mapping[str, JsonValue] = field(default_factory=dict, metadata={"json": _EXTRA})
    checks: RunChecks | None = _flat(RunChecks)


@dataclass(frozen=True, kw_only=True)
class PointContactSummary(RunSummary):
    """The summary of the point-contact bench (`experiments.point_contact`): theory (Eq. 9, 10,
    12) and, when both stages have steady samples, Eq. 40's measurement."""

    status: str
    reason: str = ""
    experiment_name: ClassVar[str] = "point_contact"
    beta0_deg: float | None = None
    k: float | None = None
    # Eq. 12: on the edge h becomes h cos(alpha), so f_t / f_a = k / cos(alpha).
    k_theory: float | None = None
    mu_a_theory: float | None = None
    mu_t_theory: float | None = None
    sim_time_s: float = 0.0
    max_abs_force_n: float = 0.0
    max_abs_mz_nm: float = 0.0
    max_penetration_mm: float = 0.0
    mu_a: float | None = None
    mu_t: float | None = None
    k_measured: float | None = None
    scenario: JsonObject
    theta0_deg: float | None = _omit_none()
    normal_n: float | None = _omit_none()
    mu_linear: float | None = _omit_none()
    slide_speed_mm_s: float | None = _omit_none()
    wall_time_s: float = 0.0
    realtime_factor: float | None = None
    extra: Mapping[str, JsonValue] = field(default_factory=dict, metadata={"json": _EXTRA})
    checks: RunChecks | None = _flat(RunChecks)

    @classmethod
    def json_keys(cls) -> frozenset[str]:
        return super().json_keys() | {"experiment"}

    def to_json_dict(self) -> JsonObject:
        """As `RunSummary`'s, with "experiment" after the reason (as the file has it)."""
        tree = super().to_json_dict()
        items = list(tree.items())
        items.insert(2, ("experiment", self.experiment_name))
        return dict(items)


def summary_class(data: JsonMapping) -> type[RunSummary]:
    """The summary class of a summary.json object: by its scenario's experiment."""
    scenario = as_object(data["scenario"], "scenario")
    if scenario.get("experiment") == PointContactSummary.experiment_name:
        return PointContactSummary
    return InsertionSummary


def summarize_insertion(
    *,
    status: str,
    reason: str,
    table: np.ndarray,
    window_mm: tuple[float, float],
    wall_s: float,
    gain_eigs: np.ndarray,
    peg_radius_m: float,
    chamfer_depth_m: float,
    scenario: JsonObject,
) -> InsertionSummary:
    """The summary of an insertion, measured on its table (the experiment adds what the run
    built and what stepping it cost: `dataclasses.replace`).

    Args:
        status, reason: how the run ended.
        table: the time series (`sim.result.COLUMNS`).
        window_mm: depth range of the window means.
        wall_s: wall-clock time of the run.
        gain_eigs: eigenvalues of the admittance loop gain (`control.loop_gain`).
        peg_radius_m: r of the jamming diagram's M_y / (r F_z).
        chamfer_depth_m: how far the hole mouth sits above depth 0 (for the diagram's l).
        scenario: the resolved scenario (`Scenario.to_dict`).
    """
    lo, hi = window_mm
    depth = table[:, DEPTH]
    window = (depth >= lo) & (depth <= hi)
    in_window = bool(window.any())

    def mean(column: int, absolute: bool = False) -> float | None:
        if not in_window:
            return None
        values = table[window, column]
        return float(np.mean(np.abs(values) if absolute else values))

    t = table[:, TIME]
    speed = None
    if window.sum() > 1:
        tw, dw = t[window], depth[window]
        speed = float((dw[-1] - dw[0]) / (tw[-1] - tw[0]))
    sim_time = float(t[-1]) if len(t) else 0.0
    point = jamming_point(table[window], peg_radius_m, chamfer_depth_m) if in_window else None
    pen = table[:, PENETRATION]
    deepest = int(np.argmax(pen)) if len(pen) else None
    turning = table[window, DTHZ] if in_window else np.zeros(0)
    fz_w = table[window, FZ] if in_window else np.zeros(0)
    reversing_share, fz_not_reversing = _reversals(table[window] if in_window else table[:0])
    return InsertionSummary(
        status=status,
        reason=reason,
        depth_reached_mm=float(depth.max()) if len(depth) else None,
        mean_fz_window_n=mean(FZ),
        mean_abs_fx_window_n=mean(FX, True),
        mean_abs_fy_window_n=mean(FY, True),
        mean_abs_mz_window_nm=mean(MZ, True),
        mean_contact_normal_window_n=mean(CONTACT_NORMAL),
        mean_abs_force_window_n=float(np.linalg.norm(table[window][:, FORCE], axis=1).mean())
        if in_window
        else None,
        window_samples=int(window.sum()),
        max_abs_force_n=float(np.abs(table[:, FORCE]).max()) if len(table) else 0.0,
        max_force_chamfer_n=_max_norm(table[depth <= CHAMFER_CROSSING_END_MM][:, FORCE]),
        max_abs_mz_nm=float(np.abs(table[:, MZ]).max()) if len(table) else 0.0,
        grip_slip_deg=float(table[-1, GRIP_SLIP]) if len(table) else 0.0,
        max_abs_grip_slip_deg=float(np.abs(table[:, GRIP_SLIP]).max()) if len(table) else 0.0,
        max_penetration_mm=float(pen[deepest]) if deepest is not None else 0.0,
        max_penetration_depth_mm=float(depth[deepest]) if deepest is not None else None,
        max_penetration_window_mm=float(pen[window].max()) if in_window else None,
        mean_fz_window_turning_pos_n=_mean_where(fz_w, turning > 0),
        mean_fz_window_turning_neg_n=_mean_where(fz_w, turning < 0),
        reversing_share=reversing_share,
        mean_fz_window_not_reversing_n=fz_not_reversing,
        insertion_speed_mm_s=speed,
        sim_time_s=sim_time,
        wall_time_s=wall_s,
        realtime_factor=sim_time / wall_s if wall_s > 0 else None,
        loop_gain_max=float(gain_eigs.max()),
        jamming_point=point,
        scenario=scenario,
    )


REVERSING_BELOW = 0.5  # a period is reversing while the peg turns at under half its median rate


def _reversals(rows: np.ndarray) -> tuple[float | None, float | None]:
    """How much of the window the twist spends reversing (Eq. 42's stroke ends: the peg's
    measured turn rate, joint 6, below `REVERSING_BELOW` of its median), and the mean F_z
    without those periods (their share of the window's F_z is R'_Fz's cost of reversing):
    (`reversing_share`, `mean_fz_window_not_reversing_n`). None for a run that does not turn."""
    if len(rows) < 3:
        return None, None
    rate = np.abs(np.diff(rows[:, Q][:, 5]) / np.diff(rows[:, TIME]))
    typical = float(np.median(rate))
    if typical < 1e-4:  # rad/s: no twist (linear insertion)
        return None, None
    reversing = rate < REVERSING_BELOW * typical
    return float(reversing.mean()), _mean_where(rows[1:, FZ], ~reversing)


CHAMFER_CROSSING_END_MM = 1.0  # depth below the chamfer's bottom where the crossing ends


def _max_norm(forces: np.ndarray) -> float | None:
    return float(np.linalg.norm(forces, axis=1).max()) if len(forces) else None


def _mean_where(values: np.ndarray, where: np.ndarray) -> float | None:
    return float(values[where].mean()) if where.any() else None


def jamming_point(rows: np.ndarray, peg_radius_m: float, chamfer_depth_m: float) -> JammingPoint:
    """The window's wrench as a point of the jamming diagram (Eq. 21-24).

    The applied wrench (minus the environment's) is taken in the plane of the lateral moment:
    y' along the mean lateral moment, x' = y' x z, so the point is (F_x' / F_z, M_y' / (r F_z))
    with l = the mean tip depth below the hole mouth (chamfer top) that the quadrangle needs.
    """
    applied = -rows[:, WRENCH].mean(axis=0)
    moment = applied[3:5]
    norm = float(np.hypot(*moment))
    u = moment / norm if norm > 0 else np.array([0.0, 1.0])
    x_axis = np.array([u[1], -u[0]])
    fz = applied[2]
    return JammingPoint(
        fx_over_fz=float(applied[:2] @ x_axis / fz),
        my_over_rfz=float(applied[3:5] @ u / (peg_radius_m * fz)),
        depth_from_mouth_mm=float(rows[:, DEPTH].mean() + 1e3 * chamfer_depth_m),
    )
