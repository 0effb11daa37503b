"""Progress on stderr: a tqdm bar on a terminal, otherwise a line every few seconds (for logs
and pipes); `SweepMonitor` is a sweep's (`jobs.Monitor`)."""

from __future__ import annotations

import math
import sys
import time

from screwbench.jobs.monitor import Monitor

PROGRESS_EVERY_S = 5.0  # progress lines on stderr when it is not a terminal


def progress_bar(total: float, desc: str, unit: str = "%"):
    """A tqdm bar on a terminal, nothing otherwise."""
    if not sys.stderr.isatty():
        return None
    from tqdm import tqdm

    fmt = "{l_bar}{bar}| {n:.0f}/{total:.0f}" + ("%" if unit == "%" else " {postfix}")
    return tqdm(total=total, desc=desc, unit=unit, bar_format=fmt)


class Throttle:
    """Says a progress line on stderr at most every `PROGRESS_EVERY_S` (for logs and pipes)."""

    def __init__(self) -> None:
        self.last = -math.inf

    def say(self, line: str, force: bool = False) -> None:
        now = time.monotonic()
        if force or now - self.last >= PROGRESS_EVERY_S:
            self.last = now
            print(line, file=sys.stderr, flush=True)


CHECKING_SHOWN_FROM = 1000  # runs: fewer are checked in about a second, without a word


class SweepMonitor(Monitor):
    """A sweep's progress on stderr: its plan, a bar on a terminal, otherwise a line every
    few seconds; reused runs are counted ("[40/40], 22 reused")."""

    def __init__(self, label: str = "sweep") -> None:
        self.label, self.done, self.total, self.reused = label, 0, 0, 0
        self.bar, self.throttle = None, Throttle()

    def checking(self, done: int, total: int) -> None:
        if total >= CHECKING_SHOWN_FROM:
            self.throttle.say(
                f"{self.label}: checking {total} runs before any runs: {done} done",
                force=done == total,
            )

    def planned(self, plan) -> None:
        self.total, self.reused, self.done = plan.total, plan.reused, plan.reused
        print(f"{self.label}: {plan.describe()}", file=sys.stderr, flush=True)
        self.bar = progress_bar(plan.total, self.label, unit="run")
        if self.bar is not None:
            self.bar.update(self.done)

    def finished(self, row) -> None:
        self.done += 1
        line = f"  [{self.done}/{self.total}] {row['name']}: {row['status']}"
        if self.bar is not None:
            self.bar.update(1)
        else:
            self.throttle.say(line, force=self.done == self.total)

    def event(self, message: str) -> None:
        print(f"{self.label}: {message}", file=sys.stderr, flush=True)

    def close(self) -> None:
        if self.bar is not None:
            self.bar.close()
        reused = f", {self.reused} reused" if self.reused else ""
        print(f"{self.label}: [{self.done}/{self.total}] done{reused}", file=sys.stderr)
