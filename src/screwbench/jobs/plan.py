"""What a sweep will do before it runs (`plan_jobs`: a resume reuses a finished row only if its
fingerprint matches and it has the outputs asked for; it says why it re-runs the others), and
which rows an interrupted sweep keeps (`kept_rows`)."""

from __future__ import annotations

from collections import Counter
from pathlib import Path
from typing import TYPE_CHECKING

from screwbench.jobs.monitor import SweepPlan
from screwbench.jobs.store import Row, row_prints, row_strings
from screwbench.outputs.run_folder import run_folder_problem
from screwbench.provenance import what_changed

if TYPE_CHECKING:
    from screwbench.jobs.job import Job


def plan_jobs(
    jobs: list[Job],
    stored: dict[str, Row],
    prints: dict[str, dict[str, str]],
    writers: tuple[str, ...] | None,
    runs_dir: Path | None = None,
) -> tuple[list[Job], SweepPlan]:
    """The jobs to run and why: no row, a failed row, a stale fingerprint, outputs asked for
    that it did not write, a run folder (under `runs_dir`) missing or damaged."""
    todo: list[Job] = []
    reasons: Counter[str] = Counter()
    for job in jobs:
        row = stored.get(job.name)
        if row is None:
            todo.append(job)
            continue
        why = "failed before" if row.get("status") == "failed" else None
        why = why or what_changed(row_prints(row), prints[job.name])
        if (
            why is None
            and writers is not None
            and not set(writers) <= set(row_strings(row, "writers"))
        ):
            why = "outputs asked for that it did not write"
        if why is None and writers and runs_dir is not None:
            why = run_folder_problem(runs_dir / job.name, writers)
        if why is not None:
            todo.append(job)
            reasons[why] += 1
    reused = len(jobs) - len(todo)
    return todo, SweepPlan(total=len(jobs), reused=reused, rerun=dict(reasons))


def kept_rows(
    stored: dict[str, Row], names: list[str], prints: dict[str, dict[str, str]]
) -> list[Row]:
    """The finished rows of this sweep's jobs that are valid for it (after an interrupt)."""
    return [
        stored[n]
        for n in names
        if n in stored
        and stored[n].get("status") != "failed"
        and what_changed(row_prints(stored[n]), prints.get(n, {})) is None
    ]
