"""Sweeps at scale: a list of runs, executed on a process pool or a Dask cluster, one row each.

A sweep is a base scenario and a list of jobs (name + `--set` overrides). Jobs come from a grid
(`--param`, `studies.grid`) or from a sweep YAML with seeded random distributions
(`studies.random_sweep`). The sweep folder is screwbench's own (`outputs.folders`). Each finished
job leaves `rows/<name>.json` (written atomically) with the fingerprint of what produced it
(`screwbench.provenance`): run the same command again and a row is reused only if its
fingerprint still matches and it has the outputs asked for; any other is run again, and the
caller is told how many and why ("3 re-run: scenario changed"). `results.csv` and
`results.parquet` are assembled from the rows.

A job that raises is a row with status "failed" and the reason. A job that kills its worker
process is found by running the jobs that were in flight one at a time, and is recorded the
same way; the rest of the sweep goes on on a new pool of the full size. Ctrl-C (SIGINT) or
SIGTERM stops the sweep within about a second: jobs not started are cancelled, the workers are
stopped, every finished row is kept, and `SweepInterruptedError` says how many.


The package: `job` (a run and the worker function that executes it into a row), `store` (the
rows on disk and results.csv / .parquet), `plan` (what a resume re-runs and why; the `Monitor`
contract), `backends` (the process pool and Dask behind one `Backend` interface), `stops`
(Ctrl-C while saving), `runner` (`run_jobs`, `validate_jobs`). The names below are imported when
first used: the command line imports this package before it may import the simulation stack.
"""

from __future__ import annotations

import importlib
from typing import TYPE_CHECKING, Any

if TYPE_CHECKING:
    from screwbench.jobs.dask_cluster import DaskWorkersError
    from screwbench.jobs.job import ROW_FIELDS, TIMING_FIELDS, Job, execute
    from screwbench.jobs.monitor import Monitor, SweepPlan
    from screwbench.jobs.runner import (
        SweepInterruptedError,
        run_jobs,
        validate_jobs,
    )
    from screwbench.jobs.store import RowStore, write_results

_NAMES = {
    "ROW_FIELDS": "job",
    "TIMING_FIELDS": "job",
    "Job": "job",
    "execute": "job",
    "Monitor": "monitor",
    "SweepPlan": "monitor",
    "DaskWorkersError": "dask_cluster",
    "SweepInterruptedError": "runner",
    "run_jobs": "runner",
    "validate_jobs": "runner",
    "RowStore": "store",
    "write_results": "store",
}


def __getattr__(name: str) -> Any:
    if name in _NAMES:
        return getattr(importlib.import_module(f"{__name__}.{_NAMES[name]}"), name)
    raise AttributeError(f"module {__name__!r} has no attribute {name!r}")


__all__ = [
    "ROW_FIELDS",
    "TIMING_FIELDS",
    "DaskWorkersError",
    "Job",
    "Monitor",
    "RowStore",
    "SweepInterruptedError",
    "SweepPlan",
    "execute",
    "run_jobs",
    "validate_jobs",
    "write_results",
]
