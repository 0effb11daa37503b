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
"""

from __future__ import annotations

import json
import os
import signal
import threading
import warnings
from collections import Counter
from collections.abc import Callable, Iterable, Iterator, Sequence
from concurrent.futures import ProcessPoolExecutor, as_completed
from concurrent.futures.process import BrokenProcessPool
from contextlib import contextmanager, nullcontext, suppress
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any, Protocol

from screwbench.errors import (
    EXIT_FAILED,
    EXIT_INTERRUPTED,
    STOP_SIGNALS,
    ConfigError,
    ScenarioFileError,
    ScrewbenchError,
    ScrewConstraintWarning,
)
from screwbench.experiments import preflight, run_scenario
from screwbench.outputs.folders import check_folder, claim_folder, write_file
from screwbench.outputs.run_folder import WITHOUT_RERUN, write_run
from screwbench.provenance import fingerprint, what_changed
from screwbench.scenario import load_scenario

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
    params: dict[str, Any] = field(default_factory=dict)
    scenario: str | None = None


def execute(
    scenario_path: str, job: Job, runs_dir: str | None, writers: Sequence[str] = WITHOUT_RERUN
) -> dict[str, Any]:
    """Run one job (in a worker) and return its row; never raises for a failing simulation.

    Args:
        scenario_path: the base scenario file.
        job: the run.
        runs_dir: where its run folder goes (runs_dir/<name>/), or None for the row only.
        writers: the outputs of its run folder (`outputs.run_folder.WRITERS`).
    """
    row: dict[str, Any] = {"name": job.name, **job.params}
    try:
        with warnings.catch_warnings():  # the sweep's caller has shown them when validating
            warnings.simplefilter("ignore", ScrewConstraintWarning)
            scenario = load_scenario(job.scenario or scenario_path, list(job.overrides))
        result = run_scenario(scenario)
        if runs_dir is not None:
            write_run(result, Path(runs_dir) / job.name, writers)
    except Exception as exc:  # a sweep records the failure and goes on
        row.update(status="failed", reason=f"{type(exc).__name__}: {exc}")
        return row
    s = result.summary
    row.update({k: s.get(k) for k in ROW_FIELDS})
    row["warnings"] = "; ".join(s.get("warnings", []))
    c = scenario.controller
    row["strategy"] = c.strategy
    row["r_over_h"] = c.effective_r_over_h
    point = s.get("jamming_point") or {}
    for key in ("fx_over_fz", "my_over_rfz", "depth_from_mouth_mm"):
        row[f"jam_{key}"] = point.get(key)
    row["summary"] = json.dumps({k: v for k, v in s.items() if k not in TIMING_FIELDS})
    return row


def _failed(job: Job, reason: str) -> dict[str, Any]:
    return {"name": job.name, **job.params, "status": "failed", "reason": reason}


class RowStore:
    """rows/<name>.json under a sweep folder: the resumable record of finished jobs."""

    def __init__(self, out_dir: Path) -> None:
        self.dir = Path(out_dir) / "rows"
        self.dir.mkdir(parents=True, exist_ok=True)

    @staticmethod
    def stored(out_dir: Path) -> dict[str, dict[str, Any]]:
        """The rows under `out_dir` (none if it has no rows/), without creating anything."""
        folder = Path(out_dir).expanduser() / "rows"
        return RowStore._read(folder) if folder.is_dir() else {}

    def load(self) -> dict[str, dict[str, Any]]:
        """Every stored row by name (unreadable rows are left out: they are run again)."""
        return self._read(self.dir)

    @staticmethod
    def _read(folder: Path) -> dict[str, dict[str, Any]]:
        rows = {}
        for p in folder.glob("*.json"):
            try:
                rows[p.stem] = json.loads(p.read_text())
            except ValueError:
                continue
        return rows

    def put(self, row: dict[str, Any]) -> None:
        write_file(self.dir / f"{row['name']}.json", json.dumps(row))

    def rows(self, names: Iterable[str]) -> list[dict[str, Any]]:
        return [json.loads((self.dir / f"{n}.json").read_text()) for n in names]


@dataclass(frozen=True, kw_only=True)
class SweepPlan:
    """What a sweep will do: `total` jobs, `reused` of them from finished rows, `rerun`
    re-run with the reason (a stale fingerprint, missing outputs, a failure), the rest new."""

    total: int
    reused: int
    rerun: dict[str, int]

    @property
    def new(self) -> int:
        return self.total - self.reused - sum(self.rerun.values())

    def describe(self) -> str:
        """ "40 runs: 22 reused, 3 re-run (scenario changed), 15 new"."""
        parts = [f"{self.reused} reused"] if self.reused else []
        parts += [f"{n} re-run ({why})" for why, n in self.rerun.items()]
        if self.new:
            parts.append(f"{self.new} new")
        return f"{self.total} runs: " + ", ".join(parts)


class Monitor(Protocol):
    """What a sweep tells its caller as it goes."""

    def planned(self, plan: SweepPlan) -> None:
        """Before any job runs."""

    def finished(self, row: dict[str, Any]) -> None:
        """A job finished (its row is stored)."""

    def event(self, message: str) -> None:
        """Something the user should know (a worker died, the pool was restarted)."""


class DaskWorkersError(ScrewbenchError):
    """The local Dask workers did not start."""

    exit_code = EXIT_FAILED

    def __init__(self, n_workers: int, timeout_s: float) -> None:
        super().__init__(
            f"--dask-local: {n_workers} Dask workers did not connect within {timeout_s:g} s; "
            "try `python -m distributed.cli.dask_worker --help` to see that Dask works here, or "
            "run with --workers"
        )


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
    writers: Sequence[str] | None = WITHOUT_RERUN,
    progress: Callable[[dict[str, Any]], None] | None = None,
    monitor: Monitor | None = None,
    fingerprints: dict[str, dict[str, str]] | None = None,
) -> list[dict[str, Any]]:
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
            `outputs.run_folder.WRITERS`); None: rows only, no run folders.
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
    if workers is not None and workers < 1:
        raise ConfigError("--workers", f"must be >= 1, got {workers}")
    if scheduler is not None:
        _check_address(scheduler)
    check_folder(Path(out_dir), "sweep")
    prints, invalid = fingerprints or {}, {}
    for job in jobs:
        if job.name not in prints:
            try:
                prints[job.name] = _prepare(scenario_path, job)
            except ConfigError as exc:
                invalid[job.name] = _failed(job, f"{type(exc).__name__}: {exc}")
    runs_dir = str(Path(out_dir) / "runs") if writers is not None else None
    writers = tuple(writers or ())
    valid_jobs = [j for j in jobs if j.name not in invalid]
    todo, plan = _plan(valid_jobs, RowStore.stored(out_dir), prints, writers if runs_dir else None)
    on_dask = bool(todo and (scheduler or dask_local))
    stops: dict[int, Any] = {}
    try:
        # The cluster before the folder: an unreachable scheduler leaves nothing behind.
        with _dask_client(scheduler, dask_local) if on_dask else nullcontext() as client:
            out_dir = claim_folder(Path(out_dir), "sweep")
            store = RowStore(out_dir)
            for row in invalid.values():
                store.put(row)
            if monitor is not None:
                monitor.planned(plan)
            record = _recorder(store, prints, list(writers) if runs_dir else [], progress, monitor)
            try:
                if on_dask:
                    _run_dask(client, str(scenario_path), todo, runs_dir, writers, record)
                elif todo:
                    n = workers or min(len(todo), os.cpu_count() or 1)
                    _run_pool(str(scenario_path), todo, runs_dir, writers, n, record, monitor)
            except KeyboardInterrupt:
                stops = _ignore_stops()  # a second Ctrl-C must not cut the saving short
                kept = _kept_rows(store.load(), names, prints)
                write_results(kept, out_dir)
                raise SweepInterruptedError(len(kept), len(jobs)) from None
    except KeyboardInterrupt:  # while the Dask workers started: the folder is as it was
        kept = _kept_rows(RowStore.stored(out_dir), names, prints)
        raise SweepInterruptedError(len(kept), len(jobs)) from None
    finally:
        for signum, handler in stops.items():
            signal.signal(signum, handler)
    rows = store.rows(names)
    write_results(rows, out_dir)
    return rows


def _recorder(
    store: RowStore,
    prints: dict[str, dict[str, str]],
    writers: list[str],
    progress: Callable[[dict[str, Any]], None] | None,
    monitor: Monitor | None,
) -> Callable[[dict[str, Any]], None]:
    """What is done with each finished row: its fingerprint and outputs noted, stored, told."""

    def record(row: dict[str, Any]) -> None:
        row["fingerprint"] = prints[row["name"]]
        row["writers"] = writers
        store.put(row)
        if progress is not None:
            progress(row)
        if monitor is not None:
            monitor.finished(row)

    return record


def validate_jobs(scenario_path: Path, jobs: list[Job]) -> dict[str, dict[str, str]]:
    """Load and check every job (`_prepare`) before any runs; their fingerprints by name.

    Raises:
        ScenarioFileError: the first invalid job's problem (naming the file and the key).
    """
    return {job.name: _prepare(scenario_path, job) for job in jobs}


def _prepare(scenario_path: Path, job: Job) -> dict[str, str]:
    """Load and check a job's scenario as the worker will (`experiments.preflight`: an unstable
    loop is refused before anything runs); its fingerprint.

    Raises:
        ScenarioFileError: the job's scenario is invalid (naming the file and the key).
    """
    path = Path(job.scenario or scenario_path)
    scenario = load_scenario(path, list(job.overrides))
    try:
        preflight(scenario)
    except ConfigError as exc:
        raise ScenarioFileError(path, exc) from None
    return fingerprint(scenario)


def _plan(
    jobs: list[Job],
    stored: dict[str, dict[str, Any]],
    prints: dict[str, dict[str, str]],
    writers: tuple[str, ...] | None,
) -> tuple[list[Job], SweepPlan]:
    """The jobs to run and why: no row, a failed row, a stale fingerprint, missing outputs."""
    todo, reasons = [], Counter()
    for job in jobs:
        row = stored.get(job.name)
        if row is None:
            todo.append(job)
            continue
        why = "failed before" if row.get("status") == "failed" else None
        why = why or what_changed(row.get("fingerprint"), prints[job.name])
        if why is None and writers is not None and not set(writers) <= set(row.get("writers", [])):
            why = "outputs asked for that it did not write"
        if why is not None:
            todo.append(job)
            reasons[why] += 1
    reused = len(jobs) - len(todo)
    return todo, SweepPlan(total=len(jobs), reused=reused, rerun=dict(reasons))


def _kept_rows(
    stored: dict[str, dict[str, Any]], names: list[str], prints: dict[str, dict[str, str]]
) -> list[dict[str, Any]]:
    """The finished rows of this sweep's jobs that are valid for it (after an interrupt)."""
    return [
        stored[n]
        for n in names
        if n in stored
        and stored[n].get("status") != "failed"
        and what_changed(stored[n].get("fingerprint"), prints.get(n, {})) is None
    ]


def _quiet_worker() -> None:
    """Pool workers leave Ctrl-C and SIGTERM (to the process group) to the parent, which
    cancels what has not started and kills them."""
    signal.signal(signal.SIGINT, signal.SIG_IGN)
    signal.signal(signal.SIGTERM, signal.SIG_IGN)


def _stop(pool: ProcessPoolExecutor) -> None:
    """Cancel what has not started and kill the workers (Python 3.11 has no public way)."""
    processes = list((getattr(pool, "_processes", None) or {}).values())
    pool.shutdown(wait=False, cancel_futures=True)
    for process in processes:
        process.kill()


def _run_pool(
    scenario_path: str,
    jobs: list[Job],
    runs_dir: str | None,
    writers: tuple[str, ...],
    workers: int,
    record: Callable[[dict[str, Any]], None],
    monitor: Monitor | None,
) -> None:
    pending = list(jobs)
    while pending:
        pool = ProcessPoolExecutor(
            max_workers=min(workers, len(pending)), initializer=_quiet_worker
        )
        futures = {pool.submit(execute, scenario_path, j, runs_dir, writers): j for j in pending}
        broken = []
        try:
            for fut in as_completed(futures):
                try:
                    record(fut.result())
                except BrokenProcessPool:
                    broken.append(futures[fut])
        except BaseException:
            _stop(pool)
            raise
        pool.shutdown(wait=True)
        # Jobs start in submission order, so the ones in flight when a worker died are the
        # first unfinished ones: at most one per worker plus the one the pool had queued.
        broken.sort(key=pending.index)
        suspects, pending = broken[: workers + 1], broken[workers + 1 :]
        if suspects and monitor is not None:
            monitor.event(
                f"a worker process died; running {len(suspects)} jobs one at a time to find "
                f"the one that killed it, then {len(pending)} more on a new pool of {workers}"
            )
        for job in suspects:
            record(_isolated(scenario_path, job, runs_dir, writers))


def _isolated(
    scenario_path: str, job: Job, runs_dir: str | None, writers: tuple[str, ...]
) -> dict[str, Any]:
    """Run one job in a fresh single-worker pool; a failed row if it kills its worker."""
    pool = ProcessPoolExecutor(max_workers=1, initializer=_quiet_worker)
    try:
        return pool.submit(execute, scenario_path, job, runs_dir, writers).result()
    except BrokenProcessPool:
        return _failed(job, "worker process died (crash in the simulation)")
    except BaseException:
        _stop(pool)
        raise
    finally:
        pool.shutdown(wait=True)


CONNECT_TIMEOUT_S = 10.0  # to reach a Dask scheduler before `--scheduler` is called unreachable
WORKER_START_TIMEOUT_S = 120.0  # for the local workers to connect (a loaded machine: ~10 s)
DEATH_TIMEOUT_S = 20  # a local worker without its scheduler for this long exits


def _check_address(scheduler: str) -> None:
    """Raise `ConfigError` if `scheduler` is not a Dask address (tcp://HOST:PORT)."""
    from distributed.comm.addressing import parse_address, parse_host_port

    try:
        scheme, location = parse_address(scheduler)
        if scheme in ("tcp", "tls"):
            parse_host_port(location)
    except (ValueError, TypeError) as exc:
        raise ConfigError("--scheduler", f"{scheduler!r} is not tcp://HOST:PORT ({exc})") from None


@contextmanager
def _dask_client(scheduler: str | None, dask_local: int | None) -> Iterator[Any]:
    """A Dask client on `scheduler`, or on a local cluster of `dask_local` workers
    (`_local_cluster`); closed on exit.

    Raises:
        ConfigError: the scheduler cannot be reached within `CONNECT_TIMEOUT_S`.
    """
    if scheduler is None:
        with _local_cluster(dask_local or 1) as client:
            yield client
        return
    from distributed import Client

    try:
        client = Client(scheduler, timeout=CONNECT_TIMEOUT_S)
    except (OSError, TimeoutError) as exc:
        raise ConfigError("--scheduler", f"{scheduler}: cannot connect ({exc})") from None
    try:
        yield client
    finally:
        with suppress(TimeoutError, OSError):  # CommClosedError is an OSError
            client.close(timeout=2)


@contextmanager
def _local_cluster(n_workers: int) -> Iterator[Any]:
    """A client of a Dask scheduler in this process and `n_workers` single-threaded workers,
    each a `dask worker` (a nanny, which restarts a worker a crash killed) in a session of its
    own.

    A terminal's Ctrl-C goes to its foreground process group, and a SIGTERM often to a whole
    group: workers in sessions of their own never see either, so stopping is this process's
    alone (it cancels the jobs and kills the workers) at any moment, also while they start. A
    worker that loses the scheduler (this process killed) exits after `DEATH_TIMEOUT_S`.

    Raises:
        DaskWorkersError: the workers did not connect within `WORKER_START_TIMEOUT_S`.
    """
    import subprocess
    import sys

    # Before distributed is imported: its log level is read then. Cancelled jobs are ours to
    # report (the one interrupted line), not the scheduler's or the workers' logs.
    os.environ.setdefault("DASK_LOGGING__DISTRIBUTED", "error")
    from distributed import Client, LocalCluster

    cluster = LocalCluster(
        n_workers=0, processes=False, protocol="tcp://", host="127.0.0.1", dashboard_address=None
    )
    worker = [sys.executable, "-m", "distributed.cli.dask_worker", cluster.scheduler_address]
    worker += ["--nthreads", "1", "--nworkers", "1", "--no-dashboard"]
    worker += ["--death-timeout", str(DEATH_TIMEOUT_S)]
    # A job's failure reaches us through its future; a worker that outlives a killed
    # screwbench logs nothing about losing its scheduler into the caller's stderr.
    quiet = dict(os.environ, DASK_LOGGING__DISTRIBUTED="critical")
    workers: list[subprocess.Popen] = []
    client = None
    try:
        with _stops_deferred():  # a Popen cut short by Ctrl-C would leave a worker unknown
            for _ in range(n_workers):
                workers.append(
                    subprocess.Popen(
                        worker, start_new_session=True, stdin=subprocess.DEVNULL, env=quiet
                    )
                )
        client = Client(cluster)
        try:
            client.wait_for_workers(n_workers, timeout=WORKER_START_TIMEOUT_S)
        except TimeoutError:
            raise DaskWorkersError(n_workers, WORKER_START_TIMEOUT_S) from None
        yield client
    finally:
        for process in workers:  # the nanny and its worker: the session's process group
            with suppress(ProcessLookupError):
                os.killpg(process.pid, signal.SIGKILL)
        for process in workers:
            process.wait()
        with suppress(TimeoutError, OSError):  # CommClosedError is an OSError
            if client is not None:
                client.close(timeout=2)
            cluster.close(timeout=2)


def _run_dask(
    client: Any,
    scenario_path: str,
    jobs: list[Job],
    runs_dir: str | None,
    writers: tuple[str, ...],
    record: Callable[[dict[str, Any]], None],
) -> None:
    from distributed import as_completed as dask_completed

    scenario_path = str(Path(scenario_path).resolve())
    if runs_dir is not None:
        runs_dir = str(Path(runs_dir).resolve())
    futures = {
        client.submit(
            execute, scenario_path, j, runs_dir, writers, key=f"run-{j.name}", pure=False
        ): j
        for j in jobs
    }
    try:
        for fut in dask_completed(futures):
            job = futures[fut]
            try:
                record(fut.result())
            except Exception as exc:  # KilledWorker and friends: the worker died on this job
                record(_failed(job, f"{type(exc).__name__}: {exc}"))
    except BaseException:
        with suppress(TimeoutError, OSError):
            client.cancel(list(futures), force=True)
        raise


@contextmanager
def _stops_deferred() -> Iterator[None]:
    """Ctrl-C and SIGTERM only noted inside; the first one noted is raised again on leaving,
    for the handler it had (a KeyboardInterrupt; ignored if it was ignored). Nothing is
    deferred outside the main thread (where signals are not handled) or when a handler was
    installed from C."""
    current = [signal.getsignal(sig) for sig in STOP_SIGNALS]
    if threading.current_thread() is not threading.main_thread() or None in current:
        yield  # a handler installed from C (None) could not be put back
        return
    noted: list[int] = []
    previous = {sig: signal.signal(sig, lambda s, _f: noted.append(s)) for sig in STOP_SIGNALS}
    try:
        yield
    finally:
        for sig, handler in previous.items():
            signal.signal(sig, handler)
        if noted:
            signal.raise_signal(noted[0])


def _ignore_stops() -> dict[int, Any]:
    """Ignore Ctrl-C and SIGTERM from now on; the handlers they had."""
    return {signum: signal.signal(signum, signal.SIG_IGN) for signum in STOP_SIGNALS}


def write_results(rows: list[dict[str, Any]], out_dir: Path) -> None:
    """results.csv and results.parquet: one row per run (the summary JSON as a string column)."""
    import csv

    import pyarrow as pa
    import pyarrow.parquet as pq

    keys: list[str] = []
    for r in rows:
        keys += [k for k in r if k not in keys]
    columns = {k: [r.get(k) for r in rows] for k in keys}
    out_dir = Path(out_dir)
    # Each file whole or not at all (an interrupt while writing leaves the previous one).
    pq.write_table(pa.table(columns), out_dir / ".results.parquet.tmp")
    os.replace(out_dir / ".results.parquet.tmp", out_dir / "results.parquet")
    with open(out_dir / ".results.csv.tmp", "w", newline="") as f:
        w = csv.DictWriter(f, fieldnames=[k for k in keys if k != "summary"], extrasaction="ignore")
        w.writeheader()
        w.writerows(rows)
    os.replace(out_dir / ".results.csv.tmp", out_dir / "results.csv")
