"""Ctrl-C or SIGTERM stops a sweep keeping its finished rows, and the resume equals a fresh run
(`jobs.stops`, `jobs.runner`)."""

from __future__ import annotations

import json
import os
import signal
import subprocess
import sys
import time

import pytest

from conftest import SCENARIOS, SHORT_TABLE5_GRID, run_cli
from screwbench.jobs import TIMING_FIELDS

pytestmark = pytest.mark.xdist_group("stops")  # one worker: the uninterrupted sweep runs once


def _summaries(folder) -> dict[str, dict]:
    rows = {}
    for p in sorted((folder / "rows").glob("*.json")):
        row = json.loads(p.read_text())
        s = json.loads(row["summary"])
        rows[row["name"]] = {k: v for k, v in s.items() if k not in TIMING_FIELDS}
    return rows


# 8 short runs (3 mm in: ~0.5 s each with building the cell), so that a stop after the first
# two lands while most are still to run.
SWEEP8 = [
    "sweep",
    str(SCENARIOS / "table5.yaml"),
    *SHORT_TABLE5_GRID,
    "--repeats",
    "4",
    "--without",
    "figures",
]


@pytest.fixture(scope="module")
def uninterrupted(tmp_path_factory):
    """The 8-run sweep's results, run without interruption."""
    folder = tmp_path_factory.mktemp("fresh")
    result = run_cli(*SWEEP8, "--workers", "2", "--out", "sw", cwd=folder)
    assert result.returncode == 0, result.stderr
    return _summaries(folder / "sw")


@pytest.mark.parametrize(
    "backend,signum",
    [
        (["--workers", "2"], signal.SIGINT),
        # slow: a local Dask cluster's start-up is most of its 13 s; the stop while the Dask
        # workers start stays in the default run (tests/jobs/test_dask_cluster.py)
        pytest.param(["--dask-local", "2"], signal.SIGINT, marks=pytest.mark.slow),
        (["--workers", "2"], signal.SIGTERM),
    ],
    ids=["pool-sigint", "dask-sigint", "pool-sigterm"],
)
def test_ctrl_c_stops_a_sweep_keeping_finished_rows(tmp_path, backend, signum, uninterrupted):
    cmd = [sys.executable, "-m", "screwbench", *SWEEP8, *backend, "--out", "sw"]
    proc = subprocess.Popen(
        cmd,
        cwd=tmp_path,
        stdout=subprocess.PIPE,
        stderr=subprocess.PIPE,
        text=True,
        start_new_session=True,  # its own process group, as a terminal's job
    )
    rows = tmp_path / "sw" / "rows"
    deadline = time.monotonic() + 120
    while not (rows.is_dir() and len(list(rows.glob("*.json"))) >= 2):  # some finished work
        assert proc.poll() is None and time.monotonic() < deadline, proc.stderr.read()
        time.sleep(0.1)
    sent = time.monotonic()
    os.killpg(proc.pid, signum)  # Ctrl-C: SIGINT to the whole process group (or a SIGTERM)
    _, err = proc.communicate(timeout=30)
    stopped_s = time.monotonic() - sent
    assert proc.returncode == 130, err[-3000:]
    assert stopped_s < 5.0, err[-3000:]
    assert "Traceback" not in err and "KeyboardInterrupt" not in err
    last = err.strip().splitlines()[-1]
    assert last.startswith("screwbench: interrupted: ") and "of 8 runs kept" in last
    kept = int(last.split("interrupted: ")[1].split()[0])
    assert 2 <= kept < 8 and len(_summaries(tmp_path / "sw")) >= kept
    # Resume: the kept rows are reused, the rest run, and every result is what an
    # uninterrupted sweep gives.
    resumed = run_cli(*cmd[3:], cwd=tmp_path)
    assert resumed.returncode == 0, resumed.stderr
    assert f"{kept} reused" in resumed.stderr
    assert _summaries(tmp_path / "sw") == uninterrupted
