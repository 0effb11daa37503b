"""The local Dask cluster (`jobs.dask_cluster`): a stop while its workers start."""

from __future__ import annotations

import os
import signal
import subprocess
import sys
import time
from pathlib import Path

import pytest

from conftest import SCENARIOS

SWEEP20 = [
    "sweep",
    str(SCENARIOS / "table5.yaml"),
    "--param",
    "controller.r_over_h=0,1",
    "--repeats",
    "10",
]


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
