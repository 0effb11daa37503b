"""The report's families of runs: what `screwbench report` runs (or reuses), each a sweep folder
under OUT/runs/ resumed by `screwbench.jobs`: the point-contact tables, the interference
fits, Table 5 with its repeats, the speed study and the ablations (`run_families`; `Plan` says
how many repeats of each)."""

from __future__ import annotations

import dataclasses
import json
from collections.abc import Callable
from dataclasses import dataclass
from pathlib import Path
from typing import Any, TypedDict

from screwbench import paper
from screwbench.errors import RunsFailedError
from screwbench.jobs.job import Job
from screwbench.jobs.runner import run_jobs
from screwbench.jobs.store import Row, row_text
from screwbench.scenario import shipped_scenarios
from screwbench.sim.summary import RunSummary
from screwbench.studies.grid import grid_overrides
from screwbench.studies.sensitivity import SensitivityEntry, sensitivity_jobs, sensitivity_rows

# Table 2's settings and the scenario of each.
TABLE2_SCENARIOS = {
    "30 mm aluminium, 0.05 mm/s": "point_contact_al30_slow.yaml",
    "30 mm steel, 0.1 mm/s": "point_contact_steel30.yaml",
    "40 mm steel, 0.1 mm/s": "point_contact_steel40.yaml",
}
PAPER_TABLE1, PAPER_TABLE4, PAPER_TABLE5 = paper.TABLE1, paper.TABLE4, paper.TABLE5
PAPER_TABLE2 = {s: (file, paper.TABLE2[s]) for s, file in TABLE2_SCENARIOS.items()}
TABLE5_R_OVER_H = [0, 0.6, 1.0, 1.5, 2.0]
SPEEDS = [0.5, 1.0, 2.0]


@dataclass(frozen=True)
class Plan:
    """How much of each family to run: repeats of Table 5 (each draws its fixture error and
    sensor bias: the scorecard's band), of the speed study, of each ablation, and of the
    point-contact and interference benches (their repeats differ in the sensor only)."""

    table5_repeats: int
    speed_repeats: int
    ablation_repeats: int = 10
    bench_repeats: int = 1
    sensitivity_repeats: int = 3
    command: str = "screwbench report"  # what made it, for the page

    @property
    def runs(self) -> int:
        """How many runs the report makes (`run_families`)."""
        table1 = len(PAPER_TABLE1) * (self.bench_repeats + 1)  # (+ its isotropic twin)
        table2 = sum(len(rows) for _, rows in PAPER_TABLE2.values()) * self.bench_repeats
        table4 = 2 * len(PAPER_TABLE4) * self.bench_repeats
        table5 = len(TABLE5_R_OVER_H) * self.table5_repeats
        speeds = 2 * len(TABLE5_R_OVER_H) * self.speed_repeats
        ablations = len(ABLATIONS) * len(TABLE5_R_OVER_H) * self.ablation_repeats
        sensitivity = len(sensitivity_jobs(self.sensitivity_repeats))
        return table1 + table2 + table4 + table5 + speeds + ablations + sensitivity

    @classmethod
    def of(cls, quick: bool, repeats: int | None = None) -> Plan:
        plan = cls(10, 3, 3, 3, 3) if quick else cls(100, 10, 10, 3, 5)
        command = "screwbench report" + (" --quick" if quick else "")
        if repeats is not None:
            plan = dataclasses.replace(
                plan, table5_repeats=repeats, ablation_repeats=min(repeats, plan.ablation_repeats)
            )
            command += f" --repeats {repeats}"
        return dataclasses.replace(plan, command=command)


# The ablation (docs/experiments.md): each candidate cause of the paper's departures from its
# theory switched off in turn, on the same draws as the full model.
ABLATIONS = {
    "twist loss (sensor and grasp torsion x100)": ["cell.tool_torsion_scale=100"],
    "friction anisotropy (isotropic mu)": ["cell.friction_anisotropy=1.0"],
    "axis offset (peg centred in the gripper)": ["misalignment.draw_peg_offset_mm=null"],
}
NORMAL_FORCE_ABLATION = "normal-force change under the screw (F_z scaled by N_linear / N_screw)"


Family = dict[str, RunSummary]  # a family's run summaries by run name


class ReportResults(TypedDict):
    """What `run_families` ran: each family's summaries (`Family`), Table 2's and the
    ablations' by setting, and the sensitivity study's entries."""

    table1: Family
    table1_isotropic: Family
    table2: dict[str, Family]
    taper: Family
    straight: Family
    table5: Family
    speeds: Family
    ablations: dict[str, Family]
    sensitivity: list[SensitivityEntry]


def _summaries(rows: list[Row]) -> Family:
    return {
        row_text(r, "name"): RunSummary.from_json_dict(json.loads(row_text(r, "summary")))
        for r in rows
        if r.get("status") != "failed"
    }


def _family(
    scenario: Path,
    grid: dict[str, list[Any]],
    repeats: int,
    out: Path,
    workers: int | None,
    progress: Callable[[str], None] | None,
    extra: tuple[str, ...] = (),
) -> Family:
    """Run (or reuse) a grid of `scenario` (`analysis.grid_overrides`: r/h 0 is linear), with
    the overrides `extra` on every run."""
    jobs = [Job(name, (*extra, *overrides)) for name, overrides in grid_overrides(grid, repeats)]
    rows = run_jobs(
        scenario,
        jobs,
        out,
        workers=workers,
        progress=None if progress is None else lambda r: progress(f"{out.name}/{r['name']}"),
    )
    failed = [f"{r['name']} ({r.get('reason', '')})" for r in rows if r.get("status") == "failed"]
    if failed:
        raise RunsFailedError(f"runs failed in {out}: {'; '.join(failed)}")
    return _summaries(rows)


def first_run(k: float) -> str:
    """The run name of the first repeat at r/h = k (as `grid_overrides` names it)."""
    return f"r_over_h={k}_rep0"


def run_families(
    out: Path,
    plan: Plan,
    workers: int | None = None,
    progress: Callable[[str], None] | None = None,
) -> ReportResults:
    """Run (or reuse) every family; return their summaries by family and run name."""
    runs = out / "runs"

    scenarios = shipped_scenarios()

    def family(file, grid, folder, repeats=1, extra=()):
        return _family(scenarios / file, grid, repeats, runs / folder, workers, progress, extra)

    k = "controller.r_over_h"
    bench = plan.bench_repeats
    table1 = family("point_contact.yaml", {k: list(PAPER_TABLE1)}, "table1", bench)
    table1_isotropic = family(
        "point_contact.yaml",
        {k: list(PAPER_TABLE1)},
        "table1_isotropic",
        1,
        ("cell.friction_anisotropy=1.0",),
    )
    table2 = {
        setting: family(file, {k: list(paper)}, f"table2_{file.removesuffix('.yaml')}", bench)
        for setting, (file, paper) in PAPER_TABLE2.items()
    }
    fits = {
        fit: family(
            f"interference_{fit}.yaml", {k: list(PAPER_TABLE4)}, f"interference_{fit}", bench
        )
        for fit in ("taper", "straight")
    }
    table5 = family("table5.yaml", {k: TABLE5_R_OVER_H}, "table5", plan.table5_repeats)
    speeds = {"controller.insertion_speed_mm_s": [0.5, 2.0], k: TABLE5_R_OVER_H}
    speed_family = family("table5.yaml", speeds, "speeds", plan.speed_repeats)
    ablations = {
        name: family(
            "table5.yaml",
            {k: TABLE5_R_OVER_H},
            f"ablation_{i}",
            plan.ablation_repeats,
            tuple(overrides),
        )
        for i, (name, overrides) in enumerate(ABLATIONS.items())
    }
    rows = run_jobs(
        scenarios / "table5.yaml",
        sensitivity_jobs(plan.sensitivity_repeats),
        runs / "sensitivity",
        workers=workers,
        writers=None,  # rows only: 6 runs per unknown and repeat
        progress=None if progress is None else lambda r: progress(f"sensitivity/{r['name']}"),
    )
    return ReportResults(
        table1=table1,
        table1_isotropic=table1_isotropic,
        table2=table2,
        taper=fits["taper"],
        straight=fits["straight"],
        table5=table5,
        speeds=speed_family,
        ablations=ablations,
        sensitivity=sensitivity_rows(rows),
    )
