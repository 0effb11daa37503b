"""The process pool (`jobs.pool`): a job that kills its worker is a failed row and the
pool is restored for the rest."""

import os
import time

from conftest import SCENARIOS
from screwbench import jobs as sweeps
from screwbench.jobs import pool

SCENARIO = SCENARIOS / "clearance_linear.yaml"


SHORT = ("run.depth_mm=4", "run.window_mm=[2,4]")


def _jobs(n=4):
    return [
        sweeps.Job(f"j{i}", SHORT + (f"misalignment.hole_tilt_deg={0.1 + 0.05 * i}",))
        for i in range(n)
    ]


def _crash_on_j1(scenario_path, job, runs_dir, writers=()):
    if job.name == "j1":
        os._exit(3)  # the worker process dies, as a segfault in MuJoCo would kill it
    time.sleep(0.3)  # long enough that every worker of a pool takes jobs
    return {"name": job.name, "status": "inserted", "pid": os.getpid()}


def test_a_job_that_kills_its_worker_is_a_failed_row(tmp_path, monkeypatch):
    monkeypatch.setattr(pool, "execute", _crash_on_j1)  # workers are forked: they see it
    rows = sweeps.run_jobs(SCENARIO, _jobs(3), tmp_path, workers=2, writers=None)
    status = {r["name"]: r["status"] for r in rows}
    assert status == {"j0": "inserted", "j1": "failed", "j2": "inserted"}
    assert "worker process died" in rows[1]["reason"]


class _Events:
    def __init__(self):
        self.messages = []

    def planned(self, plan):
        pass

    def finished(self, row):
        pass

    def event(self, message):
        self.messages.append(message)


def test_a_dead_worker_is_reported_and_the_pool_restored(tmp_path, monkeypatch):
    monkeypatch.setattr(pool, "execute", _crash_on_j1)  # workers are forked: they see it
    jobs = [sweeps.Job(f"j{i}", ("run.seed=0",)) for i in range(8)]
    events = _Events()
    rows = sweeps.run_jobs(
        SCENARIO,
        jobs,
        tmp_path,
        workers=2,
        writers=None,
        monitor=events,
    )
    status = {r["name"]: r["status"] for r in rows}
    assert status.pop("j1") == "failed" and set(status.values()) == {"inserted"}
    assert len(events.messages) == 1 and "worker process died" in events.messages[0]
    assert "on a new pool of 2" in events.messages[0]
    # The jobs after the suspects ran two at a time again, not one by one.
    late = [r["pid"] for r in rows if r["name"] in ("j5", "j6", "j7")]
    assert len(set(late)) == 2


def test_the_pool_submits_a_bounded_number_of_jobs_ahead(monkeypatch):
    """However many jobs wait, at most `IN_FLIGHT_PER_WORKER` per worker are submitted at a
    time (a sweep's memory does not grow with the jobs it has not started); rows in order."""
    from concurrent.futures import ThreadPoolExecutor

    state = {"submitted": 0, "recorded": 0, "most": 0}

    class Counting(ThreadPoolExecutor):  # threads stand in for the worker processes
        def __init__(self, max_workers, initializer=None, initargs=()):
            super().__init__(max_workers)

        def submit(self, fn, *args):
            state["submitted"] += 1
            state["most"] = max(state["most"], state["submitted"] - state["recorded"])
            return super().submit(fn, *args)

    def record(row):
        state["recorded"] += 1
        names.append(row["name"])

    names: list[str] = []
    monkeypatch.setattr(pool, "ProcessPoolExecutor", Counting)
    monkeypatch.setattr(pool, "execute", lambda path, job, runs, writers: {"name": job.name})
    jobs = [sweeps.Job(f"j{i}", ()) for i in range(500)]
    pool.run_pool(str(SCENARIO), jobs, None, (), 2, record, None)
    assert state["submitted"] == state["recorded"] == 500
    assert state["most"] <= pool.IN_FLIGHT_PER_WORKER * 2
    assert sorted(names, key=lambda n: int(n[1:])) == [j.name for j in jobs]
