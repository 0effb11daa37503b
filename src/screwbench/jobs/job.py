"""A run of a sweep (`Job`) and the worker function that executes it into a row (`execute`)."""

from __future__ import annotations

import json
import warnings
from collections.abc import Sequence
from dataclasses import dataclass, field
from pathlib import Path

from screwbench.errors import ScrewConstraintWarning
from screwbench.experiments import run_scenario
from screwbench.jobs.store import Row
from screwbench.json_types import JsonValue
from screwbench.outputs.run_folder import write_run, writers_without
from screwbench.scenario import load_scenario
from screwbench.sim.summary import InsertionSummary

# Summary fields that measure the machine, not the physics (left out of "identical" checks).
TIMING_FIELDS = ("wall_time_s", "realtime_factor", "mj_step_time_s")
ROW_FIELDS = (
    "status",
    "reason",
    "depth_reached_mm",
    "mean_fz_window_n",
    "mean_abs_fx_window_n",
    "mean_abs_fy_window_n",
    "max_abs_force_n",
    "max_abs_mz_nm",
    "max_abs_grip_slip_deg",
    "max_penetration_mm",
    "insertion_speed_mm_s",
    "sim_time_s",
    "wall_time_s",
    "valid",
)


@dataclass(frozen=True)
class Job:
    """One run of a sweep: a unique name and the overrides applied to the base scenario (or to
    the job's own `scenario` file, when it has one)."""

    name: str
    overrides: tuple[str, ...]
    params: dict[str, JsonValue] = field(default_factory=dict)
    scenario: str | None = None


def execute(
    scenario_path: str, job: Job, runs_dir: str | None, writers: Sequence[str] | None = None
) -> Row:
    """Run one job (in a worker) and return its row; never raises for a failing simulation.

    Args:
        scenario_path: the base scenario file.
        job: the run.
        runs_dir: where its run folder goes (runs_dir/<name>/), or None for the row only.
        writers: the outputs of its run folder (`outputs.run_folder.WRITERS`; default all but
            the rerun recording).
    """
    row: Row = {"name": job.name, **job.params}
    try:
        with warnings.catch_warnings():  # the sweep's caller has shown them when validating
            warnings.simplefilter("ignore", ScrewConstraintWarning)
            scenario = load_scenario(job.scenario or scenario_path, list(job.overrides))
        result = run_scenario(scenario)
        if runs_dir is not None:
            chosen = writers_without(["rerun"]) if writers is None else writers
            write_run(result, Path(runs_dir) / job.name, chosen)
    except Exception as exc:  # a sweep records the failure and goes on
        row.update(status="failed", reason=f"{type(exc).__name__}: {exc}")
        return row
    s = result.summary
    tree = s.to_json_dict()
    row.update({k: tree.get(k) for k in ROW_FIELDS})
    row["warnings"] = "; ".join(s.warnings)
    versions = {} if s.checks is None else s.checks.versions
    row.update({f"{k}_version": v for k, v in versions.items()})
    row["strategy"] = scenario.controller.strategy
    row["r_over_h"] = scenario.effective_r_over_h
    point = s.jamming_point if isinstance(s, InsertionSummary) else None
    row["jam_fx_over_fz"] = None if point is None else point.fx_over_fz
    row["jam_my_over_rfz"] = None if point is None else point.my_over_rfz
    row["jam_depth_from_mouth_mm"] = None if point is None else point.depth_from_mouth_mm
    row["summary"] = json.dumps({k: v for k, v in tree.items() if k not in TIMING_FIELDS})
    return row


def failed_row(job: Job, reason: str) -> Row:
    return {"name": job.name, **job.params, "status": "failed", "reason": reason}
