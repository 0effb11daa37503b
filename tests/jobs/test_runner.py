"""Running a sweep (`jobs.runner`): the pool and Dask give the same rows, a resume skips
finished runs, a failing scenario is a row."""

from conftest import SCENARIOS
from screwbench import jobs as sweeps

SCENARIO = SCENARIOS / "clearance_linear.yaml"


SHORT = ("run.depth_mm=4", "run.window_mm=[2,4]")


def _jobs(n=4):
    return [
        sweeps.Job(f"j{i}", SHORT + (f"misalignment.hole_tilt_deg={0.1 + 0.05 * i}",))
        for i in range(n)
    ]


def test_dask_local_cluster_gives_the_process_pool_rows(tmp_path):
    pool_rows = sweeps.run_jobs(SCENARIO, _jobs(), tmp_path / "pool", workers=2, writers=None)
    dask_rows = sweeps.run_jobs(SCENARIO, _jobs(), tmp_path / "dask", dask_local=2, writers=None)
    assert [r["status"] for r in pool_rows] == ["inserted"] * 4
    for a, b in zip(pool_rows, dask_rows, strict=True):
        assert a["summary"] == b["summary"]  # the whole summary.json but the timings, bit for bit
        assert {k: v for k, v in a.items() if k != "wall_time_s"} == {
            k: v for k, v in b.items() if k != "wall_time_s"
        }
    assert (tmp_path / "dask" / "results.parquet").is_file()
    import pyarrow.parquet as pq

    assert pq.read_table(tmp_path / "dask" / "results.parquet").num_rows == 4


def test_resume_skips_finished_runs_and_retries_failed_ones(tmp_path):
    jobs = _jobs(3)
    first = []
    sweeps.run_jobs(SCENARIO, jobs[:2], tmp_path, workers=2, writers=None, progress=first.append)
    assert sorted(r["name"] for r in first) == ["j0", "j1"]
    # A failed row as a sweep stores it (`runner._recorder`): its fingerprint and writers, so
    # that only its status says to run it again (one without a fingerprint would be re-run as
    # "no fingerprint", whatever the plan did with failed rows).
    prints = sweeps.validate_jobs(SCENARIO, jobs)
    failed = {"name": "j2", "status": "failed", "reason": "worker process died"}
    store = sweeps.RowStore(tmp_path)
    store.put({**failed, "fingerprint": prints["j2"], "writers": []})
    again = []
    rows = sweeps.run_jobs(SCENARIO, jobs, tmp_path, workers=2, writers=None, progress=again.append)
    assert [r["name"] for r in again] == ["j2"]  # only the failed one ran again
    assert [r["status"] for r in rows] == ["inserted"] * 3


def test_a_failing_scenario_is_a_failed_row(tmp_path):
    rows = sweeps.run_jobs(
        SCENARIO, [sweeps.Job("bad", ("cell.friction=-1",))], tmp_path, workers=1, writers=None
    )
    assert rows[0]["status"] == "failed" and "cell.friction" in rows[0]["reason"]


def test_local_workers_are_at_most_one_per_run():
    """`--workers 10000` or `--dask-local 8` on 2 runs start 2 (they started all of them)."""
    from screwbench.jobs.backends import backend_for

    assert backend_for(10000, None, None, 2).workers == 2
    assert backend_for(None, None, 8, 2).workers == 2
    assert backend_for(None, None, 8, 2).dask_local == 2
    assert backend_for(2, None, None, 40).workers == 2
    assert backend_for(None, None, None, 0).workers == 1  # everything reused: a pool of one


def test_the_estimate_counts_rounds_of_one_run_per_worker():
    from screwbench.jobs.monitor import SweepPlan
    from screwbench.jobs.runner import _with_estimate
    from screwbench.jobs.size import describe_time, run_seconds
    from screwbench.scenario import load_scenario

    per_run = run_seconds(load_scenario(SCENARIO))
    plan = SweepPlan(total=2, reused=0, rerun={})
    wide = _with_estimate(plan, SCENARIO, 2, 10000)  # more workers than runs: one round
    assert (wide.workers, wide.estimate_s) == (2, per_run)
    assert _with_estimate(plan, SCENARIO, 3, 2).estimate_s == 2 * per_run  # 2 rounds, not 1.5
    assert describe_time(0.2) == "under 1 s"  # (it said "about 0 s")
