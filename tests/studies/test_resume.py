"""Resume by content, not by name; Ctrl-C keeps finished work; a dead worker is reported and
the pool restored."""

from __future__ import annotations

import json
import os
import signal
import subprocess
import sys
import time
from pathlib import Path

import pytest

from conftest import SCENARIOS, one_line_error, run_cli
from screwbench.studies.jobs import TIMING_FIELDS

GRID = [
    "--param",
    "controller.r_over_h=0,1",
    "--param",
    "run.depth_mm=2",
    "--param",
    "run.window_mm=[0,2]",
]


def _summaries(folder) -> dict[str, dict]:
    rows = {}
    for p in sorted((folder / "rows").glob("*.json")):
        row = json.loads(p.read_text())
        s = json.loads(row["summary"])
        rows[row["name"]] = {k: v for k, v in s.items() if k not in TIMING_FIELDS}
    return rows


def test_an_edited_scenario_is_run_again_not_reused(tmp_path):
    scenario = tmp_path / "t5.yaml"
    text = (SCENARIOS / "table5.yaml").read_text()
    scenario.write_text(text)
    first = run_cli("sweep", str(scenario), *GRID, "--out", "sw", cwd=tmp_path)
    assert first.returncode == 0, first.stderr
    before = _summaries(tmp_path / "sw")
    scenario.write_text(text.replace("friction: 0.15", "friction: 0.30"))
    second = run_cli("sweep", str(scenario), *GRID, "--out", "sw", cwd=tmp_path)
    assert second.returncode == 0, second.stderr
    assert "2 runs: 2 re-run (scenario changed)" in second.stderr
    after = _summaries(tmp_path / "sw")
    for name in before:
        assert before[name]["scenario"]["cell"]["friction"] == 0.15
        assert after[name]["scenario"]["cell"]["friction"] == 0.30
    third = run_cli("sweep", str(scenario), *GRID, "--out", "sw", cwd=tmp_path)
    assert "2 runs: 2 reused" in third.stderr and "[2/2] done, 2 reused" in third.stderr


def test_a_changed_model_or_screwbench_is_named():
    current = {"scenario": "a", "model": "b", "code": "c", "version": "0.1.0"}
    from screwbench.provenance import what_changed

    assert what_changed(current, dict(current)) is None
    assert what_changed(current, dict(current, model="x")) == "model parameters changed"
    assert what_changed(current, dict(current, code="x")) == "screwbench changed"
    assert what_changed(None, current).startswith("no fingerprint")


def test_a_resumed_sweep_writes_the_recordings_it_is_asked_for(tmp_path):
    scenario = str(SCENARIOS / "table5.yaml")
    assert run_cli("sweep", scenario, *GRID, "--out", "sw", cwd=tmp_path).returncode == 0
    again = run_cli("sweep", scenario, *GRID, "--out", "sw", "--rerun", cwd=tmp_path)
    assert again.returncode == 0, again.stderr
    assert "re-run (outputs asked for that it did not write)" in again.stderr
    for run in (tmp_path / "sw" / "runs").iterdir():
        assert (run / "run.rrd").stat().st_size > 0


SWEEP20 = [
    "sweep",
    str(SCENARIOS / "table5.yaml"),
    "--param",
    "controller.r_over_h=0,1",
    "--repeats",
    "10",
]


@pytest.fixture(scope="module")
def uninterrupted(tmp_path_factory):
    """The 20-run sweep's results, run without interruption."""
    folder = tmp_path_factory.mktemp("fresh")
    result = run_cli(*SWEEP20, "--workers", "2", "--out", "sw", cwd=folder)
    assert result.returncode == 0, result.stderr
    return _summaries(folder / "sw")


@pytest.mark.parametrize(
    "backend,signum",
    [
        (["--workers", "2"], signal.SIGINT),
        (["--dask-local", "2"], signal.SIGINT),
        (["--workers", "2"], signal.SIGTERM),
    ],
    ids=["pool-sigint", "dask-sigint", "pool-sigterm"],
)
def test_ctrl_c_stops_a_sweep_keeping_finished_rows(tmp_path, backend, signum, uninterrupted):
    cmd = [sys.executable, "-m", "screwbench", *SWEEP20, *backend, "--out", "sw"]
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
    assert last.startswith("screwbench: interrupted: ") and "of 20 runs kept" in last
    kept = int(last.split("interrupted: ")[1].split()[0])
    assert 2 <= kept < 20 and len(_summaries(tmp_path / "sw")) >= kept
    # Resume: the kept rows are reused, the rest run, and every result is what an
    # uninterrupted sweep gives.
    resumed = run_cli(*cmd[3:], cwd=tmp_path)
    assert resumed.returncode == 0, resumed.stderr
    assert f"{kept} reused" in resumed.stderr
    assert _summaries(tmp_path / "sw") == uninterrupted


def _dask_workers(pid: int) -> list[int]:
    """The `dask worker` processes whose parent is `pid` (from /proc)."""
    found = []
    for entry in os.listdir("/proc"):
        if entry.isdigit():
            try:
                stat = Path(f"/proc/{entry}/stat").read_text()
                cmdline = Path(f"/proc/{entry}/cmdline").read_bytes()
            except OSError:
                continue
            if int(stat.rsplit(")", 1)[1].split()[1]) == pid and b"dask_worker" in cmdline:
                found.append(int(entry))
    return found


def _alive(pid: int) -> bool:
    try:
        return Path(f"/proc/{pid}/stat").read_text().rsplit(")", 1)[1].split()[0] != "Z"
    except OSError:
        return False


@pytest.mark.skipif(not os.path.isdir("/proc"), reason="reads /proc")
def test_ctrl_c_while_the_dask_workers_start_stops_at_once(tmp_path):
    cmd = [sys.executable, "-m", "screwbench", *SWEEP20, "--dask-local", "2", "--out", "sw"]
    proc = subprocess.Popen(
        cmd, cwd=tmp_path, stderr=subprocess.PIPE, text=True, start_new_session=True
    )
    deadline = time.monotonic() + 60
    while not (workers := _dask_workers(proc.pid)):  # the workers are starting
        assert proc.poll() is None and time.monotonic() < deadline, proc.stderr.read()
        time.sleep(0.05)
    sent = time.monotonic()
    os.killpg(proc.pid, signal.SIGINT)  # the terminal's group: the workers are not in it
    time.sleep(0.2)
    os.killpg(proc.pid, signal.SIGINT)  # a second Ctrl-C does not cut the stop short
    _, err = proc.communicate(timeout=30)
    stopped_s = time.monotonic() - sent
    assert proc.returncode == 130, err[-3000:]
    assert stopped_s < 5.0 and "Traceback" not in err, err[-3000:]
    assert err.strip().splitlines()[-1].startswith("screwbench: interrupted")
    assert not any(_alive(pid) for pid in workers)  # no worker left behind


def test_a_bad_scheduler_or_two_backends_are_refused_before_anything_is_written(tmp_path):
    sweep = [*SWEEP20[:4], "--out", "sw"]
    err = one_line_error(run_cli(*sweep, "--scheduler", "notaurl", cwd=tmp_path))
    assert err.startswith("screwbench: --scheduler: 'notaurl' is not tcp://HOST:PORT")
    both = run_cli(*sweep, "--workers", "2", "--dask-local", "2", cwd=tmp_path)
    assert both.returncode == 2 and "not allowed with argument" in both.stderr
    assert not (tmp_path / "sw").exists()
