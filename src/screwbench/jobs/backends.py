"""Where a sweep's jobs run, behind one interface (`Backend`): the local process pool
(`PoolBackend`) or a Dask cluster (`DaskBackend`: an existing scheduler, or a local cluster
started for the sweep). `backend_for` picks one from the command line's flags."""

from __future__ import annotations

import os
from abc import ABC, abstractmethod
from collections.abc import Callable, Iterator
from contextlib import contextmanager
from typing import Any

from screwbench.errors import ConfigError
from screwbench.jobs.job import Job
from screwbench.jobs.monitor import Monitor
from screwbench.jobs.store import Row

Record = Callable[[Row], None]


class Backend(ABC):
    """Runs jobs and hands each finished row to `record`, as it arrives; `workers` says on how
    many workers (None: a cluster of unknown size)."""

    workers: int | None = None

    @contextmanager
    def session(self) -> Iterator[None]:
        """What must stand before the sweep's folder is claimed (a cluster's connection: an
        unreachable scheduler leaves nothing behind); closed on exit."""
        yield

    @abstractmethod
    def run(
        self,
        scenario_path: str,
        jobs: list[Job],
        runs_dir: str | None,
        writers: tuple[str, ...],
        record: Record,
        monitor: Monitor | None,
    ) -> None:
        """Execute `jobs` (inside `session`), recording each row; KeyboardInterrupt stops it."""


class PoolBackend(Backend):
    """A local process pool of `workers` processes (`jobs.pool`)."""

    def __init__(self, workers: int) -> None:
        self.processes = self.workers = workers

    def run(self, scenario_path, jobs, runs_dir, writers, record, monitor) -> None:
        from screwbench.jobs.pool import run_pool

        run_pool(scenario_path, jobs, runs_dir, writers, self.processes, record, monitor)


class DaskBackend(Backend):
    """A Dask cluster: the scheduler at `scheduler`, or `dask_local` local workers
    (`jobs.dask_cluster`)."""

    def __init__(self, scheduler: str | None, dask_local: int | None) -> None:
        from screwbench.jobs.dask_cluster import check_address

        if scheduler is not None:
            check_address(scheduler)
        self.scheduler, self.dask_local = scheduler, dask_local
        self.workers = None if scheduler is not None else (dask_local or 1)
        self.client: Any = None

    @contextmanager
    def session(self) -> Iterator[None]:
        from screwbench.jobs.dask_cluster import dask_client

        with dask_client(self.scheduler, self.dask_local) as client:
            self.client = client
            try:
                yield
            finally:
                self.client = None

    def run(self, scenario_path, jobs, runs_dir, writers, record, monitor) -> None:
        from screwbench.jobs.dask_cluster import run_dask

        run_dask(self.client, scenario_path, jobs, runs_dir, writers, record)


def backend_for(
    workers: int | None, scheduler: str | None, dask_local: int | None, n_jobs: int
) -> Backend:
    """The backend the flags ask for: Dask for `scheduler` or `dask_local`, else a pool of
    `workers` processes (default: one per core). Local workers are at most one per job: more
    would only start and wait (`--workers 10000` on 2 runs is 2 processes, `--dask-local 8`
    on 2 runs 2 Dask workers).

    Raises:
        ConfigError: `--workers` below 1, or a `--scheduler` that is not tcp://HOST:PORT.
    """
    if workers is not None and workers < 1:
        raise ConfigError("--workers", f"must be >= 1, got {workers}")
    most = max(1, n_jobs)
    if scheduler is not None or dask_local is not None:
        return DaskBackend(scheduler, None if dask_local is None else min(dask_local, most))
    return PoolBackend(min(workers or os.cpu_count() or 1, most))
