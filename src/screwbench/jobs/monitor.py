"""What a sweep tells its caller as it goes (`Monitor`), and the plan it tells first
(`SweepPlan`). Light: the command line imports it before the simulation stack."""

from __future__ import annotations

from abc import ABC
from dataclasses import dataclass

from screwbench.jobs.store import Row


@dataclass(frozen=True, kw_only=True)
class SweepPlan:
    """What a sweep will do: `total` jobs, `reused` of them from finished rows, `rerun`
    re-run with the reason (a stale fingerprint, missing outputs, a failure), the rest new."""

    total: int
    reused: int
    rerun: dict[str, int]
    estimate_s: float | None = None  # the wall-clock time of the runs to do (`jobs.size`)
    workers: int | None = None  # on how many workers (None: a cluster of unknown size)

    @property
    def new(self) -> int:
        return self.total - self.reused - sum(self.rerun.values())

    def describe(self) -> str:
        """ "40 runs: 22 reused, 3 re-run (scenario changed), 15 new; about 20 s on 2
        workers"."""
        parts = [f"{self.reused} reused"] if self.reused else []
        parts += [f"{n} re-run ({why})" for why, n in self.rerun.items()]
        if self.new:
            parts.append(f"{self.new} new")
        text = f"{self.total} runs: " + ", ".join(parts)
        if self.estimate_s is not None and self.total > self.reused:
            from screwbench.jobs.size import describe_time

            on = f" on {self.workers} worker{'s' * (self.workers != 1)}" if self.workers else ""
            text += f"; {describe_time(self.estimate_s)}{on}"
        return text


class Monitor(ABC):  # noqa: B024 (every hook has a default: do nothing)
    """What a sweep tells its caller as it goes (each hook does nothing unless overridden)."""

    def checking(self, done: int, total: int) -> None:
        """`done` of the `total` jobs checked before any runs (`validate_jobs`)."""

    def planned(self, plan: SweepPlan) -> None:
        """Before any job runs."""

    def finished(self, row: Row) -> None:
        """A job finished (its row is stored)."""

    def event(self, message: str) -> None:
        """Something the user should know (a worker died, the pool was restarted)."""
