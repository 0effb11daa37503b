"""Sweeps: process pool vs Dask give the same rows, resume skips finished runs, a crash is a row."""

import json
import math
import os
import time

import numpy as np
import pytest

from conftest import SCENARIOS
from screwbench.cli import main
from screwbench.studies import jobs as sweeps
from screwbench.studies import random_sweep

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
    store = sweeps.RowStore(tmp_path)
    store.put({"name": "j2", "status": "failed", "reason": "interrupted"})
    again = []
    rows = sweeps.run_jobs(SCENARIO, jobs, tmp_path, workers=2, writers=None, progress=again.append)
    assert [r["name"] for r in again] == ["j2"]  # only the failed one ran again
    assert [r["status"] for r in rows] == ["inserted"] * 3


def _crash_on_j1(scenario_path, job, runs_dir, writers=()):
    if job.name == "j1":
        os._exit(3)  # the worker process dies, as a segfault in MuJoCo would kill it
    time.sleep(0.3)  # long enough that every worker of a pool takes jobs
    return {"name": job.name, "status": "inserted", "pid": os.getpid()}


def test_a_job_that_kills_its_worker_is_a_failed_row(tmp_path, monkeypatch):
    monkeypatch.setattr(sweeps, "execute", _crash_on_j1)  # workers are forked: they see it
    rows = sweeps.run_jobs(SCENARIO, _jobs(3), tmp_path, workers=2, writers=None)
    status = {r["name"]: r["status"] for r in rows}
    assert status == {"j0": "inserted", "j1": "failed", "j2": "inserted"}
    assert "worker process died" in rows[1]["reason"]


def test_a_failing_scenario_is_a_failed_row(tmp_path):
    rows = sweeps.run_jobs(
        SCENARIO, [sweeps.Job("bad", ("cell.friction=-1",))], tmp_path, workers=1, writers=None
    )
    assert rows[0]["status"] == "failed" and "cell.friction" in rows[0]["reason"]


def test_random_jobs_are_seeded_and_the_cli_reports_success_rates(tmp_path):
    sweep_file = tmp_path / "jam.yaml"
    sweep_file.write_text(
        f"scenario: {SCENARIO}\n"
        "samples: 2\nseed: 7\n"
        "set: [run.depth_mm=3, 'run.window_mm=[1,3]']\n"
        "strategies:\n"
        "  linear: [controller.strategy=linear]\n"
        "random:\n  misalignment.hole_tilt_deg: {uniform: [0.1, 0.3]}\n"
        "  misalignment.hole_offset_mm: [{normal: [0, 0.1]}, {uniform: [0.2, 0.3]}]\n"
    )
    spec = random_sweep.load_sweep_file(sweep_file)
    a, b = random_sweep.random_jobs(spec), random_sweep.random_jobs(spec)
    # `set` reaches every job, before the draw and the strategy's own overrides.
    assert all(j.overrides[:2] == ("run.depth_mm=3", "run.window_mm=[1,3]") for j in a)
    assert a[0].overrides[-1] == "controller.strategy=linear"
    # A vector key is drawn per component, set as a list, and tabled as key[0], key[1].
    (offset,) = [o for o in a[0].overrides if o.startswith("misalignment.hole_offset_mm=")]
    x, y = (
        a[0].params["misalignment.hole_offset_mm[0]"],
        a[0].params["misalignment.hole_offset_mm[1]"],
    )
    assert offset == f"misalignment.hole_offset_mm={[x, y]}" and 0.2 <= y <= 0.3
    assert (
        a == b
        and a[0].params["misalignment.hole_tilt_deg"] != a[1].params["misalignment.hole_tilt_deg"]
    )
    assert 0.1 <= a[0].params["misalignment.hole_tilt_deg"] <= 0.3
    assert main(["sweep", str(sweep_file), "--out", str(tmp_path / "out"), "--workers", "2"]) == 0
    rates = json.loads((tmp_path / "out" / "success_rates.json").read_text())
    assert sum(b["runs"] for b in rates["bins"]["linear"]) == 2
    assert (tmp_path / "out" / "success_rate.png").is_file()


def test_bad_sweep_file_is_exit_2(tmp_path, capsys):
    bad = tmp_path / "bad.yaml"
    bad.write_text(
        f"scenario: {SCENARIO}\nsamples: 2\nrandom:\n  cell.friction: {{beta: [1, 2]}}\n"
    )
    assert main(["sweep", str(bad)]) == 2
    err = capsys.readouterr().err.strip()
    assert len(err.splitlines()) == 1 and "random.cell.friction" in err
    bad.write_text(f"scenario: {SCENARIO}\nset: run.depth_mm=3\nrandom: {{}}\n")
    assert main(["sweep", str(bad)]) == 2
    err = capsys.readouterr().err.strip()
    assert len(err.splitlines()) == 1 and ": set" in err and "KEY.PATH=VALUE" in err
    with pytest.raises(SystemExit):
        main(["sweep"])


@pytest.mark.parametrize("zero", [0, 0.0])
def test_grid_r_over_h_zero_means_linear_however_written(zero):
    from screwbench.studies.grid import grid_overrides

    (name, overrides), (_, screw) = grid_overrides({"controller.r_over_h": [zero, 1.0]}, 1)
    assert overrides == ["controller.strategy=linear", "run.seed=0"]
    assert screw == ["controller.r_over_h=1.0", "controller.strategy=screw", "run.seed=0"]


def test_success_rates_carry_the_wilson_interval():
    """8 of 26 inserted: the 95 % Wilson interval in closed form, (p + z^2/2n +- z sqrt(p(1-p)/n
    + z^2/4n^2)) / (1 + z^2/n), z = 1.95996; 0 of n has a lower bound of exactly 0."""
    rows = [
        {
            "variant": "v",
            "x": 0.5,
            "status": "inserted" if i < 8 else "jammed",
            "depth_reached_mm": 1.0,
            "mean_fz_window_n": None,
        }
        for i in range(26)
    ] + [{"variant": "v", "x": 1.5, "status": "jammed", "depth_reached_mm": 1.0}] * 5
    low_bin, high_bin = random_sweep.success_rates(rows, "x", np.array([0.0, 1.0, 2.0]))["v"]
    n, p, z = 26, 8 / 26, 1.959963985
    centre, half = p + z**2 / (2 * n), z * math.sqrt(p * (1 - p) / n + z**2 / (4 * n**2))
    expected = [(centre - half) / (1 + z**2 / n), (centre + half) / (1 + z**2 / n)]
    assert low_bin["success_rate"] == pytest.approx(p)
    assert low_bin["ci95"] == pytest.approx(expected, rel=1e-6)
    assert high_bin["ci95"][0] == 0.0 and 0.4 < high_bin["ci95"][1] < 0.5  # 0 of 5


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
    monkeypatch.setattr(sweeps, "execute", _crash_on_j1)  # workers are forked: they see it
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


def test_a_grid_axis_beyond_rh_and_speed_is_a_column_and_its_own_comparison_rows(tmp_path):
    from screwbench.studies.grid import run_grid

    grid = {
        "controller.admittance_step_mm": [0.4, 0.6],
        "run.depth_mm": [4],
        "run.window_mm": ["[2,4]"],
    }
    comparison = run_grid(SCENARIO, grid, tmp_path, workers=2)
    steps = [r["controller.admittance_step_mm"] for r in comparison.rows]
    assert steps == [0.4, 0.6]  # not pooled into one row
    assert "controller.admittance_step_mm = 0.4" in comparison.text
    import csv

    with open(tmp_path / "results.csv") as fh:
        rows = list(csv.DictReader(fh))
    assert sorted(float(r["controller.admittance_step_mm"]) for r in rows) == [0.4, 0.6]
