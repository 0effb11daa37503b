"""Which unknowns matter: each swept entry of `UNKNOWNS` moved to the two ends of its range, one
at a time, on shared draws (the same seeds draw the same fixture error and sensor noise at both
ends), and what that does to Table 5's R'_Fz at r/h 1 and 2 and to its linear F_z
(`sensitivity_jobs`, `sensitivity_rows`; the report's tornado chart).

At each end R'_Fz is the ratio of the F_z means over the repeats, each end's screw runs divided
by its own linear runs, as Table 5 forms it. The change is high end minus low end.
"""

from __future__ import annotations

import json
from collections.abc import Sequence
from typing import Any, TypedDict

import numpy as np

from screwbench.experiments.base import window_fz
from screwbench.jobs.job import Job
from screwbench.jobs.store import Row, row_text
from screwbench.sim.summary import RunSummary
from screwbench.studies.unknowns import UNKNOWNS, Unknown

# Table 5's linear run and its screw at r/h 1 and 2: the cases of this study and of the
# convergence study (`studies.convergence`).
CASES = {
    "linear": ("controller.strategy=linear",),
    "r/h 1": ("controller.strategy=screw", "controller.r_over_h=1"),
    "r/h 2": ("controller.strategy=screw", "controller.r_over_h=2"),
}
ENDS = ("low", "high")
HEADER = [
    "unknown",
    "kind",
    "R'_Fz r/h 1: low end %",
    "high end %",
    "change pp",
    "R'_Fz r/h 2: low end %",
    "high end %",
    "change pp",
    "linear F_z: low end N",
    "high end N",
    "change %",
]


def swept() -> list[Unknown]:
    """The unknowns with a range to sweep in Table 5's cell."""
    return [u for u in UNKNOWNS if u.swept]


def sensitivity_jobs(repeats: int) -> list[Job]:
    """Per swept unknown, end, case and repeat, one job (its params say which)."""
    jobs = []
    for i, unknown in enumerate(swept()):
        for end in ENDS:
            for c, (case, overrides) in enumerate(CASES.items()):
                for seed in range(repeats):
                    jobs.append(
                        Job(
                            f"u{i:02d}_{end}_c{c}_rep{seed}",
                            (*getattr(unknown, end), *overrides, f"run.seed={seed}"),
                            {"unknown": unknown.quantity, "end": end, "case": case, "seed": seed},
                        )
                    )
    return jobs


class RatioChange(TypedDict):
    """R'_Fz (%) at the low and the high end of an unknown's range, and its change (pp)."""

    low: float | None
    high: float | None
    change_pp: float | None


class ForceChange(TypedDict):
    """The linear F_z (N) at the low and the high end, and its change (%)."""

    low: float | None
    high: float | None
    change_pct: float | None


# One unknown's entry of the study (`sensitivity_rows`).
SensitivityEntry = TypedDict(
    "SensitivityEntry",
    {
        "unknown": str,
        "kind": str,
        "r/h 1": RatioChange,
        "r/h 2": RatioChange,
        "linear_fz_n": ForceChange,
    },
)


def sensitivity_rows(rows: Sequence[Row]) -> list[SensitivityEntry]:
    """Per swept unknown: R'_Fz at r/h 1 and 2 and the linear F_z at each end, and the change
    (None where an end has no usable run: not valid, or no window)."""
    fz: dict[tuple[str, str, str], list[float]] = {}
    for r in rows:
        raw = r.get("summary")
        if r.get("status") == "failed" or not isinstance(raw, str):
            continue
        s = RunSummary.from_json_dict(json.loads(raw))
        value = window_fz(s)
        if value is not None:
            key = (row_text(r, "unknown"), row_text(r, "end"), row_text(r, "case"))
            fz.setdefault(key, []).append(value)
    out = []
    for unknown in swept():

        def mean(end: str, case: str, q: str = unknown.quantity) -> float | None:
            values = fz.get((q, end, case))
            return float(np.mean(values)) if values else None

        def runs(end: str, case: str, q: str = unknown.quantity) -> list[float]:
            return fz.get((q, end, case), [])

        def ratio(case: str) -> RatioChange:
            ends = [ratio_of_means_pct(runs(end, case), runs(end, "linear")) for end in ENDS]
            return {"low": ends[0], "high": ends[1], "change_pp": _diff(ends[0], ends[1])}

        lin_low, lin_high = mean("low", "linear"), mean("high", "linear")
        change = 100 * (lin_high / lin_low - 1) if lin_low and lin_high is not None else None
        entry: SensitivityEntry = {
            "unknown": unknown.quantity,
            "kind": unknown.kind,
            "r/h 1": ratio("r/h 1"),
            "r/h 2": ratio("r/h 2"),
            "linear_fz_n": {"low": lin_low, "high": lin_high, "change_pct": change},
        }
        out.append(entry)
    return out


def ratio_of_means_pct(screw_fz_n: list[float], linear_fz_n: list[float]) -> float | None:
    """R'_Fz (%) as Table 5 forms it: the mean F_z of the screw runs over that of the linear
    runs (None if either has no run or the linear mean is 0)."""
    if not screw_fz_n or not linear_fz_n:
        return None
    linear = float(np.mean(linear_fz_n))
    return 100 * float(np.mean(screw_fz_n)) / linear if linear else None


def _diff(low: float | None, high: float | None) -> float | None:
    return None if low is None or high is None else high - low


def table_rows(entries: list[SensitivityEntry]) -> list[list[Any]]:
    """`HEADER`'s rows, the largest change of R'_Fz at r/h 2 first."""

    def size(e: SensitivityEntry) -> float:
        return abs(e["r/h 2"]["change_pp"] or 0.0) + abs(e["r/h 1"]["change_pp"] or 0.0)

    return [
        [
            e["unknown"],
            e["kind"],
            e["r/h 1"]["low"],
            e["r/h 1"]["high"],
            e["r/h 1"]["change_pp"],
            e["r/h 2"]["low"],
            e["r/h 2"]["high"],
            e["r/h 2"]["change_pp"],
            e["linear_fz_n"]["low"],
            e["linear_fz_n"]["high"],
            e["linear_fz_n"]["change_pct"],
        ]
        for e in sorted(entries, key=size, reverse=True)
    ]
