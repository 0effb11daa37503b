"""The Dask backend: an existing cluster (`--scheduler`, checked before anything is written) or a
local one (`--dask-local`: a scheduler in this process and `dask worker` nannies in sessions of
their own, so that only screwbench sees a stop and kills them)."""

from __future__ import annotations

import os
import signal
from collections.abc import Callable, Iterator
from contextlib import contextmanager, suppress
from pathlib import Path
from typing import Any

from screwbench.errors import EXIT_FAILED, ConfigError, ScrewbenchError
from screwbench.jobs.job import Job, execute, failed_row
from screwbench.jobs.parent_watch import PARENT_ENV, parent_death_signal
from screwbench.jobs.pool import IN_FLIGHT_PER_WORKER
from screwbench.jobs.stops import stops_deferred
from screwbench.jobs.store import Row

PRELOAD = "screwbench.jobs.parent_watch"  # a Dask preload: `parent_watch.dask_setup`


class DaskWorkersError(ScrewbenchError):
    """The local Dask workers did not start."""

    exit_code = EXIT_FAILED

    def __init__(self, n_workers: int, timeout_s: float) -> None:
        super().__init__(
            f"--dask-local: {n_workers} Dask workers did not connect within {timeout_s:g} s; "
            "try `python -m distributed.cli.dask_worker --help` to see that Dask works here, or "
            "run with --workers"
        )


CONNECT_TIMEOUT_S = 10.0  # to reach a Dask scheduler before `--scheduler` is called unreachable
WORKER_START_TIMEOUT_S = 120.0  # for the local workers to connect (a loaded machine: ~10 s)
DEATH_TIMEOUT_S = 20  # a local worker without its scheduler for this long exits


def check_address(scheduler: str) -> None:
    """Raise `ConfigError` if `scheduler` is not a Dask address (tcp://HOST:PORT)."""
    from distributed.comm.addressing import parse_address, parse_host_port

    try:
        scheme, location = parse_address(scheduler)
        if scheme in ("tcp", "tls"):
            parse_host_port(location)
    except (ValueError, TypeError) as exc:
        raise ConfigError("--scheduler", f"{scheduler!r} is not tcp://HOST:PORT ({exc})") from None


@contextmanager
def dask_client(scheduler: str | None, dask_local: int | None) -> Iterator[Any]:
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
    # The nanny and its worker end with screwbench (`parent_watch`), killed or not.
    worker += ["--preload", PRELOAD, "--preload-nanny", PRELOAD]
    # A job's failure reaches us through its future; a worker that outlives a killed
    # screwbench logs nothing about losing its scheduler into the caller's stderr.
    quiet = dict(os.environ, DASK_LOGGING__DISTRIBUTED="critical")
    quiet[PARENT_ENV] = str(os.getpid())
    workers: list[subprocess.Popen] = []
    client = None
    try:
        with stops_deferred():  # a Popen cut short by Ctrl-C would leave a worker unknown
            for _ in range(n_workers):
                workers.append(
                    subprocess.Popen(
                        worker,
                        start_new_session=True,
                        stdin=subprocess.DEVNULL,
                        env=quiet,
                        preexec_fn=parent_death_signal,  # (the nanny; its worker: the preload)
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


def run_dask(
    client: Any,
    scenario_path: str,
    jobs: list[Job],
    runs_dir: str | None,
    writers: tuple[str, ...],
    record: Callable[[Row], None],
) -> None:
    from distributed import as_completed as dask_completed

    scenario_path = str(Path(scenario_path).resolve())
    if runs_dir is not None:
        runs_dir = str(Path(runs_dir).resolve())
    queue = iter(jobs)
    futures: dict[Any, Job] = {}

    def submit_next() -> Any:
        job = next(queue, None)
        if job is None:
            return None
        fut = client.submit(
            execute, scenario_path, job, runs_dir, writers, key=f"run-{job.name}", pure=False
        )
        futures[fut] = job
        return fut

    # At most a few jobs per worker thread submitted at a time: the scheduler's memory does
    # not grow with the jobs not started yet.
    ahead = IN_FLIGHT_PER_WORKER * max(1, sum(client.nthreads().values()))
    first = [f for f in (submit_next() for _ in range(ahead)) if f is not None]
    try:
        completed = dask_completed(first)
        for fut in completed:
            job = futures.pop(fut)
            try:
                record(fut.result())
            except Exception as exc:  # KilledWorker and friends: the worker died on this job
                record(failed_row(job, f"{type(exc).__name__}: {exc}"))
            if (nxt := submit_next()) is not None:
                completed.add(nxt)
    except BaseException:
        with suppress(TimeoutError, OSError):
            client.cancel(list(futures), force=True)
        raise
