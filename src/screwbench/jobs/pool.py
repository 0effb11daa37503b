"""The local process pool backend: one process per worker, a job that kills its worker isolated
and recorded as failed, the pool restored for the rest; Ctrl-C cancels what has not started and
kills the workers."""

from __future__ import annotations

import os
import signal
from collections.abc import Callable
from concurrent.futures import FIRST_COMPLETED, Future, ProcessPoolExecutor, wait
from concurrent.futures.process import BrokenProcessPool

from screwbench.jobs.job import Job, execute, failed_row
from screwbench.jobs.monitor import Monitor
from screwbench.jobs.parent_watch import die_with_parent
from screwbench.jobs.store import Row

IN_FLIGHT_PER_WORKER = 2  # jobs submitted ahead per worker


def _quiet_worker(parent_pid: int) -> None:
    """Pool workers leave Ctrl-C and SIGTERM (to the process group) to the parent, which
    cancels what has not started and kills them; they die with it (`parent_watch`)."""
    signal.signal(signal.SIGINT, signal.SIG_IGN)
    signal.signal(signal.SIGTERM, signal.SIG_IGN)
    die_with_parent(parent_pid)


def _stop(pool: ProcessPoolExecutor) -> None:
    """Cancel what has not started and kill the workers (Python 3.11 has no public way)."""
    processes = list((getattr(pool, "_processes", None) or {}).values())
    pool.shutdown(wait=False, cancel_futures=True)
    for process in processes:
        process.kill()


def run_pool(
    scenario_path: str,
    jobs: list[Job],
    runs_dir: str | None,
    writers: tuple[str, ...],
    workers: int,
    record: Callable[[Row], None],
    monitor: Monitor | None,
) -> None:
    """Run `jobs` on a pool of `workers` processes, at most `IN_FLIGHT_PER_WORKER` per worker
    submitted at a time (a sweep's memory does not grow with the jobs not started yet)."""
    pending = list(jobs)
    while pending:
        pool = ProcessPoolExecutor(
            max_workers=min(workers, len(pending)),
            initializer=_quiet_worker,
            initargs=(os.getpid(),),
        )
        in_flight: dict[Future, int] = {}  # the future of each submitted job: its index
        broken: list[int] = []
        submitted = 0
        try:
            while in_flight or (submitted < len(pending) and not broken):
                while (
                    not broken
                    and submitted < len(pending)
                    and len(in_flight) < (IN_FLIGHT_PER_WORKER * workers)
                ):
                    job = pending[submitted]
                    fut = pool.submit(execute, scenario_path, job, runs_dir, writers)
                    in_flight[fut] = submitted
                    submitted += 1
                done, _ = wait(in_flight, return_when=FIRST_COMPLETED)
                for fut in sorted(done, key=in_flight.__getitem__):
                    index = in_flight.pop(fut)
                    try:
                        record(fut.result())
                    except BrokenProcessPool:
                        broken.append(index)
        except BaseException:
            _stop(pool)
            raise
        pool.shutdown(wait=True)
        # Jobs start in submission order, so the ones in flight when a worker died are the
        # first unfinished ones: at most one per worker plus the one the pool had queued.
        broken_jobs = [pending[i] for i in sorted(broken)]
        suspects = broken_jobs[: workers + 1]
        pending = broken_jobs[workers + 1 :] + pending[submitted:]
        if suspects and monitor is not None:
            monitor.event(
                f"a worker process died; running {len(suspects)} jobs one at a time to find "
                f"the one that killed it, then {len(pending)} more on a new pool of {workers}"
            )
        for job in suspects:
            record(_isolated(scenario_path, job, runs_dir, writers))


def _isolated(scenario_path: str, job: Job, runs_dir: str | None, writers: tuple[str, ...]) -> Row:
    """Run one job in a fresh single-worker pool; a failed row if it kills its worker."""
    pool = ProcessPoolExecutor(max_workers=1, initializer=_quiet_worker, initargs=(os.getpid(),))
    try:
        return pool.submit(execute, scenario_path, job, runs_dir, writers).result()
    except BrokenProcessPool:
        return failed_row(job, "worker process died (crash in the simulation)")
    except BaseException:
        _stop(pool)
        raise
    finally:
        pool.shutdown(wait=True)
