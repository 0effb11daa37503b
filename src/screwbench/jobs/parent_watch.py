"""Workers die with their parent: a sweep's worker processes end when screwbench does, also when
it is killed without a word (`kill -9`, an out-of-memory killer, a CI timeout).

Two means, both in every worker: the kernel's parent-death signal (Linux `prctl
PR_SET_PDEATHSIG`: SIGKILL the moment the parent dies), and a thread that looks every
`WATCH_PERIOD_S` whether the screwbench process (`PARENT_ENV`) still runs and ends its process
if not (what a Dask worker needs: its parent is its nanny, not screwbench; and a fallback where
there is no prctl). A pool worker calls `die_with_parent` in its initializer; a local Dask
worker and its nanny load this module as a Dask preload (`dask_setup`).
"""

from __future__ import annotations

import ctypes
import os
import signal
import sys
import threading
import time
from typing import Any

PARENT_ENV = "SCREWBENCH_PARENT_PID"  # the screwbench process a worker belongs to
WATCH_PERIOD_S = 0.25
_PR_SET_PDEATHSIG = 1


def alive(pid: int) -> bool:
    """Whether process `pid` runs (a zombie counts as gone)."""
    try:
        os.kill(pid, 0)
    except ProcessLookupError:
        return False
    except PermissionError:
        return True
    try:
        with open(f"/proc/{pid}/stat") as f:
            return f.read().rsplit(")", 1)[1].split()[0] != "Z"
    except OSError:
        return True  # no /proc: kill(0) said it is there


def parent_death_signal() -> bool:
    """Ask the kernel to SIGKILL this process when its parent dies (Linux); False elsewhere."""
    if not sys.platform.startswith("linux"):
        return False
    try:
        libc = ctypes.CDLL(None, use_errno=True)
        return libc.prctl(_PR_SET_PDEATHSIG, int(signal.SIGKILL), 0, 0, 0) == 0
    except (OSError, AttributeError):
        return False


def watch(pid: int) -> threading.Thread:
    """A daemon thread that ends this process as soon as process `pid` is gone."""

    def run() -> None:
        while alive(pid):
            time.sleep(WATCH_PERIOD_S)
        os._exit(0)  # nothing of a dead sweep is worth finishing: its parent cannot record it

    thread = threading.Thread(target=run, name="screwbench-parent-watch", daemon=True)
    thread.start()
    return thread


def die_with_parent(parent_pid: int | None = None) -> None:
    """In a worker, first thing: end with `parent_pid` (default: this process's parent now).
    If the parent is already gone (it died before this ran), end at once."""
    pid = os.getppid() if parent_pid is None else parent_pid
    parent_death_signal()
    if not alive(pid):
        os._exit(0)
    watch(pid)


def dask_setup(service: Any) -> None:
    """Dask's preload hook (`dask worker --preload` and `--preload-nanny`): end with the
    screwbench process named by `PARENT_ENV`."""
    pid = os.environ.get(PARENT_ENV)
    if pid is not None:
        die_with_parent(int(pid))
