"""Running a sweep (`run_jobs`): every job checked first (`validate_jobs`), the finished rows
reused, the rest executed on a backend, each row stored as it arrives, Ctrl-C keeping what is
finished (`SweepInterruptedError`)."""

from __future__ import annotations

import dataclasses
import math
import re
import signal
import warnings
from collections.abc import Callable, Sequence
from contextlib import ExitStack
from pathlib import Path
from typing import Any

from screwbench.errors import (
    EXIT_INTERRUPTED,
    ConfigError,
    ScenarioFileError,
    ScrewbenchError,
    ScrewConstraintWarning,
)
from screwbench.experiments import preflight
from screwbench.jobs.backends import backend_for
from screwbench.jobs.job import Job, failed_row
from screwbench.jobs.monitor import Monitor, SweepPlan
from screwbench.jobs.plan import kept_rows, plan_jobs
from screwbench.jobs.size import run_seconds
from screwbench.jobs.stops import ignore_stops
from screwbench.jobs.store import Row, RowStore, row_text, write_results
from screwbench.json_types import JsonValue
from screwbench.outputs.folders import (
    check_folder,
    claim_folder,
    folder_lock,
    held_lock,
    remove_stale_staging,
)
from screwbench.outputs.run_folder import writers_without
from screwbench.provenance import fingerprint
from screwbench.scenario import Scenario, load_scenario

SWEEP_OUTPUTS = ("<every registered writer but rerun>",)  # `run_jobs`' default `writers`


class SweepInterruptedError(ScrewbenchError):
    """Ctrl-C or SIGTERM stopped a sweep; the finished rows are kept (the CLI exits 130)."""

    exit_code = EXIT_INTERRUPTED

    def __init__(self, kept: int, total: int) -> None:
        self.kept, self.total = kept, total
        super().__init__(
            f"interrupted: {kept} of {total} runs kept; run the same command to resume"
        )


def run_jobs(
    scenario_path: Path,
    jobs: list[Job],
    out_dir: Path,
    workers: int | None = None,
    scheduler: str | None = None,
    dask_local: int | None = None,
    writers: Sequence[str] | None = SWEEP_OUTPUTS,
    progress: Callable[[Row], None] | None = None,
    monitor: Monitor | None = None,
    fingerprints: dict[str, dict[str, str]] | None = None,
) -> list[Row]:
    """Execute the jobs without a valid finished row in `out_dir`; return every job's row, in
    job order. A job whose scenario is invalid is a failed row (callers that must refuse bad
    input before anything runs call `validate_jobs` first and pass its `fingerprints`).

    Args:
        scenario_path: the base scenario file.
        jobs: the runs (names unique).
        out_dir: sweep folder (rows/, runs/, results.csv, results.parquet); new, empty, or a
            screwbench sweep folder.
        workers: local process-pool size (default: one per core, at most one per job).
        scheduler: address of a Dask scheduler (tcp://HOST:PORT) to run on instead.
        dask_local: start a Dask LocalCluster with this many single-threaded workers.
        writers: the outputs of each run's folder (runs/<name>/, written by the worker;
            `outputs.run_folder.WRITERS`); `SWEEP_OUTPUTS`: every registered one but the
            rerun recording; None: rows only, no run folders.
        progress: called with each new row as it arrives.
        monitor: told the plan, each row and events (`Monitor`).
        fingerprints: the jobs' fingerprints from `validate_jobs` (saves loading them again).

    Raises:
        ConfigError: duplicate job names or an unusable folder.
        SweepInterruptedError: Ctrl-C or SIGTERM (finished rows kept).
    """
    names = [j.name for j in jobs]
    if len(set(names)) != len(names):
        raise ConfigError("sweep", "job names must be unique")
    backend_for(workers, scheduler, dask_local, len(jobs))  # the flags checked before the folder
    check_folder(Path(out_dir), "sweep")
    prints, invalid, prepare = dict(fingerprints or {}), {}, _Preparer(scenario_path)
    for job in jobs:
        if job.name not in prints:
            try:
                prints[job.name] = prepare(job)
            except ConfigError as exc:
                invalid[job.name] = failed_row(job, f"{type(exc).__name__}: {exc}")
    runs_dir = str(Path(out_dir) / "runs") if writers is not None else None
    chosen = tuple(writers_without(["rerun"]) if writers is SWEEP_OUTPUTS else writers or ())
    valid_jobs = [j for j in jobs if j.name not in invalid]
    runs = Path(runs_dir) if runs_dir is not None else None
    todo, plan = plan_jobs(
        valid_jobs, RowStore.stored(out_dir), prints, chosen if runs_dir else None, runs
    )
    backend = backend_for(workers, scheduler, dask_local, len(todo))  # no more workers than runs
    stops: dict[int, Any] = {}
    with ExitStack() as held:
        if Path(out_dir).expanduser().is_dir():  # a folder being written is refused at once
            held.enter_context(folder_lock(claim_folder(Path(out_dir), "sweep")))
        try:
            # The backend before a new folder: an unreachable scheduler leaves nothing behind.
            if todo:
                held.enter_context(backend.session())
            out_dir = claim_folder(Path(out_dir), "sweep")
            if not held_lock(out_dir):
                held.enter_context(folder_lock(out_dir))
            todo, plan = plan_jobs(  # again, under the lock: what is stored now
                valid_jobs, RowStore.stored(out_dir), prints, chosen if runs_dir else None, runs
            )
            plan = _with_estimate(plan, scenario_path, len(todo), backend.workers)
            if runs_dir is not None:
                remove_stale_staging(Path(runs_dir))  # a killed worker's half-written run
            store = RowStore(out_dir)
            for row in invalid.values():
                store.put(row)
            if monitor is not None:
                monitor.planned(plan)
            record = _recorder(store, prints, list(chosen) if runs_dir else [], progress, monitor)
            try:
                if todo:
                    backend.run(str(scenario_path), todo, runs_dir, chosen, record, monitor)
            except KeyboardInterrupt:
                stops = ignore_stops()  # a second Ctrl-C must not cut the saving short
                kept = kept_rows(store.load(), names, prints)
                write_results(kept, out_dir)
                raise SweepInterruptedError(len(kept), len(jobs)) from None
        except KeyboardInterrupt:  # while the Dask workers started: the folder is as it was
            kept = kept_rows(RowStore.stored(out_dir), names, prints)
            raise SweepInterruptedError(len(kept), len(jobs)) from None
        finally:
            for signum, handler in stops.items():
                signal.signal(signum, handler)
        rows = store.rows(names)
        write_results(rows, out_dir)
    return rows


def _with_estimate(
    plan: SweepPlan, scenario_path: Path, todo: int, workers: int | None
) -> SweepPlan:
    """The plan with the time its runs will take (`jobs.size`), from the base scenario: in
    rounds of one run per worker, on no more workers than runs (`workers` None: a cluster of
    unknown size, taken as one worker)."""
    with warnings.catch_warnings():
        warnings.simplefilter("ignore", ScrewConstraintWarning)
        try:
            per_run = run_seconds(load_scenario(scenario_path))
        except ConfigError:  # (a sweep of recorded scenarios has no base file: no estimate)
            return plan
    if workers is not None:
        workers = max(1, min(workers, todo))
    rounds = math.ceil(todo / (workers or 1))
    return dataclasses.replace(plan, estimate_s=per_run * rounds, workers=workers)


def _recorder(
    store: RowStore,
    prints: dict[str, dict[str, str]],
    writers: list[str],
    progress: Callable[[Row], None] | None,
    monitor: Monitor | None,
) -> Callable[[Row], None]:
    """What is done with each finished row: its fingerprint and outputs noted, stored, told."""

    def record(row: Row) -> None:
        fingerprint: dict[str, JsonValue] = dict(prints[row_text(row, "name")])
        written: list[JsonValue] = list(writers)
        row["fingerprint"], row["writers"] = fingerprint, written
        store.put(row)
        if progress is not None:
            progress(row)
        if monitor is not None:
            monitor.finished(row)

    return record


def validate_jobs(
    scenario_path: Path, jobs: list[Job], monitor: Monitor | None = None
) -> dict[str, dict[str, str]]:
    """Load and check every job (`_Preparer`) before any runs; their fingerprints by name
    (`monitor` is told how far the check is).

    Raises:
        ScenarioFileError: the first invalid job's problem (naming the file and the key).
    """
    prepare, prints = _Preparer(scenario_path), {}
    for i, job in enumerate(jobs):
        prints[job.name] = prepare(job)
        if monitor is not None and ((i + 1) % 100 == 0 or i + 1 == len(jobs)):
            monitor.checking(i + 1, len(jobs))
    return prints


_SEED = re.compile(r"^run\.seed=(\d{1,10})$")


class _Preparer:
    """Loads and checks jobs' scenarios as the workers will (`experiments.preflight`: an
    unstable loop is refused before anything runs) and gives their fingerprints. Repeats of one
    grid point differ only in `run.seed`: the point is loaded and preflighted once, and each
    repeat is that scenario with its seed, validated again (the seed decides the draws)."""

    def __init__(self, scenario_path: Path) -> None:
        self.scenario_path = Path(scenario_path)
        self._points: dict[tuple[Path, tuple[str, ...]], Scenario] = {}

    def __call__(self, job: Job) -> dict[str, str]:
        """The job's fingerprint.

        Raises:
            ScenarioFileError: the job's scenario is invalid (naming the file and the key).
        """
        path = Path(job.scenario or self.scenario_path)
        seeds = [m for m in map(_SEED.match, job.overrides) if m is not None]
        if len(seeds) != 1:  # no seed, or one given twice: the whole way (which says why)
            return self._load(path, job.overrides, check_seed=False)
        rest = tuple(o for o in job.overrides if _SEED.match(o) is None)
        point = self._points.get((path, rest))
        if point is None:
            self._load(path, rest, check_seed=True)
            point = self._points[(path, rest)]
        scenario = dataclasses.replace(
            point, run=dataclasses.replace(point.run, seed=int(seeds[0].group(1)))
        )
        try:
            scenario.validate()
        except ConfigError as exc:
            raise ScenarioFileError(path, exc) from None
        return fingerprint(scenario)

    def _load(self, path: Path, overrides: tuple[str, ...], *, check_seed: bool) -> dict[str, str]:
        scenario = load_scenario(path, list(overrides))
        try:
            preflight(scenario)
        except ConfigError as exc:
            raise ScenarioFileError(path, exc) from None
        if check_seed:
            self._points[(path, overrides)] = scenario
        return fingerprint(scenario)
