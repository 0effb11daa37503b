"""Workers die with their parent (`jobs.parent_watch`): `kill -9` of a sweep, as an
out-of-memory killer or a CI timeout sends it, leaves no process of it behind, on the pool and on
`--dask-local`, and the folder holds only finished runs, which a resume reuses."""

from __future__ import annotations

import json
import os
import signal
import subprocess
import sys
import time
from pathlib import Path

import pytest

from conftest import SCENARIOS, SHORT_TABLE5_GRID, run_cli
from screwbench.jobs.parent_watch import PARENT_ENV, alive

SWEEP = [
    "sweep",
    str(SCENARIOS / "table5.yaml"),
    *SHORT_TABLE5_GRID,
    "--repeats",
    "3",
    "--without",
    "figures",
]


def _descendants_of(pid: int, cwd: Path) -> list[int]:
    """Processes that belong to the sweep `pid` started in `cwd`: those running in that folder
    (pool workers inherit it) or carrying the sweep's pid in their environment (Dask workers)."""
    found = []
    marker = f"{PARENT_ENV}={pid}".encode()
    for entry in os.listdir("/proc"):
        if not entry.isdigit() or int(entry) == os.getpid():
            continue
        try:
            here = Path(os.readlink(f"/proc/{entry}/cwd"))
            env = Path(f"/proc/{entry}/environ").read_bytes()
        except OSError:
            continue
        if (here == cwd or marker in env) and alive(int(entry)):
            found.append(int(entry))
    return found


@pytest.mark.skipif(not sys.platform.startswith("linux"), reason="reads /proc")
@pytest.mark.parametrize(
    "backend",
    # slow: Dask's workers and nannies run the same watch as a preload; its cluster's start-up
    # is most of the 9 s (the pool's kill -9 stays in the default run)
    [["--workers", "2"], pytest.param(["--dask-local", "2"], marks=pytest.mark.slow)],
    ids=["pool", "dask"],
)
def test_kill_9_of_a_sweep_leaves_no_worker_and_only_finished_runs(tmp_path, backend):
    proc = subprocess.Popen(
        [sys.executable, "-m", "screwbench", *SWEEP, *backend, "--out", "sw"],
        cwd=tmp_path,
        stdout=subprocess.DEVNULL,
        stderr=subprocess.DEVNULL,
        start_new_session=True,
    )
    rows = tmp_path / "sw" / "rows"
    deadline = time.monotonic() + 120
    while not (rows.is_dir() and any(rows.glob("*.json"))):  # the workers are simulating
        assert proc.poll() is None and time.monotonic() < deadline
        time.sleep(0.05)
    assert _descendants_of(proc.pid, tmp_path.resolve())  # the probe sees the workers
    os.kill(proc.pid, signal.SIGKILL)
    proc.wait()
    killed = time.monotonic()
    while _descendants_of(proc.pid, tmp_path.resolve()) and time.monotonic() - killed < 5:
        time.sleep(0.1)
    left = _descendants_of(proc.pid, tmp_path.resolve())
    for pid in left:  # a failing test leaves nothing running either
        os.kill(pid, signal.SIGKILL)
    assert left == []
    kept = len(list(rows.glob("*.json")))
    time.sleep(1.0)
    assert len(list(rows.glob("*.json"))) == kept  # nobody simulates into the folder any more
    runs = tmp_path / "sw" / "runs"
    for folder in runs.iterdir():
        if not folder.name.startswith("."):  # a finished run is whole
            json.loads((folder / "summary.json").read_text())
    resumed = run_cli(*SWEEP, "--workers", "2", "--out", "sw", cwd=tmp_path)
    assert resumed.returncode == 0, resumed.stderr
    assert f"{kept} reused" in resumed.stderr or kept == 0
    assert not [p for p in runs.iterdir() if p.name.startswith(".")]  # stale staging removed
    assert len(list(rows.glob("*.json"))) == 6


def test_a_worker_whose_parent_is_gone_ends_at_once():
    """`die_with_parent` in a process whose parent has died: it exits instead of working on."""
    child = subprocess.run(
        [
            sys.executable,
            "-c",
            "import time; from screwbench.jobs.parent_watch import die_with_parent\n"
            "die_with_parent(2**22 + 12345)\ntime.sleep(30)\nraise SystemExit(7)",
        ],
        timeout=20,
    )
    assert child.returncode == 0


def test_the_watch_ends_a_process_when_its_parent_dies(tmp_path):
    """A grandchild watching its parent (which is then killed) ends within a second."""
    script = tmp_path / "tree.py"
    script.write_text(
        "import subprocess, sys, time\n"
        "kid = subprocess.Popen([sys.executable, '-c', 'import os, time\\n"
        "from screwbench.jobs.parent_watch import watch\\n"
        "watch(os.getppid()); time.sleep(60)'])\n"
        "print(kid.pid, flush=True)\n"
        "time.sleep(60)\n"
    )
    parent = subprocess.Popen([sys.executable, str(script)], stdout=subprocess.PIPE, text=True)
    kid = int(parent.stdout.readline())
    time.sleep(0.5)
    assert alive(kid)
    parent.kill()
    parent.wait()
    deadline = time.monotonic() + 5
    while alive(kid) and time.monotonic() < deadline:
        time.sleep(0.05)
    assert not alive(kid)
