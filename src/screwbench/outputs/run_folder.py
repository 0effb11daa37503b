"""A run's output folder: the writers (`WRITERS`) and `write_run`.

A writer (contract: `Writer`) writes one kind of output of a `RunResult` into a folder and
returns the file names it wrote: `summary` (summary.json), `timeseries` (timeseries.csv),
`figures` (the experiment's plots: `screwbench.experiments`), `rerun` (run.rrd). Everything is
first written into a temporary folder beside the target and moved into place at the end, so an
interrupted or failed run leaves no half-written output folder; a folder that is not a
screwbench run folder is never replaced (`outputs.folders`).

To add an output format: a `Writer` class and it in the registry's tuple below; every
registered writer runs by default (a sweep leaves the recording out by name unless asked).
"""

from __future__ import annotations

import json
import shutil
from abc import ABC, abstractmethod
from collections.abc import Sequence
from pathlib import Path
from typing import ClassVar

from screwbench.experiments import experiment_of
from screwbench.outputs.folders import (
    check_folder,
    kind_of,
    mark,
    replace_folder,
    staging_folder,
)
from screwbench.outputs.timeseries import table_is_whole, write_table
from screwbench.registry import Registry
from screwbench.sim.result import RunResult


class Writer(ABC):
    """An output of a run folder: writes its files into the staging folder of the run."""

    name: ClassVar[str]

    @abstractmethod
    def write(self, result: RunResult, folder: Path) -> list[str]:
        """Write this output of `result` into `folder`; return the file names written."""


class SummaryWriter(Writer):
    name = "summary"

    def write(self, result: RunResult, folder: Path) -> list[str]:
        tree = result.summary.to_json_dict()
        (folder / "summary.json").write_text(json.dumps(tree, indent=2) + "\n")
        return ["summary.json"]


class TimeseriesWriter(Writer):
    name = "timeseries"

    def write(self, result: RunResult, folder: Path) -> list[str]:
        write_table(result.table, folder / "timeseries.csv")
        return ["timeseries.csv"]


class FiguresWriter(Writer):
    """The experiment's per-run figures (`Experiment.figures`)."""

    name = "figures"

    def write(self, result: RunResult, folder: Path) -> list[str]:
        return experiment_of(result.scenario).figures(result, folder)


class RerunWriter(Writer):
    """The rerun recording `run.rrd` (`outputs.rerun_log`)."""

    name = "rerun"

    def write(self, result: RunResult, folder: Path) -> list[str]:
        from screwbench.outputs.rerun_log import write_recording  # rerun is slow to import

        write_recording(result, folder / "run.rrd")
        return ["run.rrd"]


WRITERS: Registry[Writer] = Registry("output writer", "writers")
for _writer in (SummaryWriter(), TimeseriesWriter(), FiguresWriter(), RerunWriter()):
    WRITERS.add(_writer)


def writers_without(left_out: Sequence[str] = (), param: str | None = None) -> tuple[str, ...]:
    """Every registered writer, in registration order, but those left out by name.

    Raises:
        UnknownNameError: a name left out that is not a registered writer (under `param`, the
            flag that named it, if given).
    """
    for name in left_out:
        WRITERS.check(name, param)
    return tuple(n for n in WRITERS if n not in left_out)


def write_run(result: RunResult, out_dir: Path, writers: Sequence[str] | None = None) -> list[str]:
    """Write the outputs of `result` into the run folder `out_dir` (created, or replaced as a
    whole if it is a screwbench run folder).

    Args:
        result: the run.
        out_dir: its folder.
        writers: the outputs to write (default: every registered writer, `writers_without`).

    Returns:
        The names of the files written, in writer order.

    Raises:
        ConfigError: `out_dir` exists and is not a screwbench run folder (nothing is written).
    """
    out_dir = Path(out_dir)
    writers = writers_without() if writers is None else writers
    check_folder(out_dir, "run")
    for name in writers:
        WRITERS.check(name)
    staging = staging_folder(out_dir)
    written: list[str] = []
    try:
        mark(staging, "run")
        for name in writers:
            written += WRITERS.get(name).write(result, staging)
        replace_folder(staging, out_dir, "run")
    except BaseException:
        shutil.rmtree(staging, ignore_errors=True)
        raise
    return written


def run_folder_problem(folder: Path, writers: Sequence[str]) -> str | None:
    """Why the run folder `folder` does not hold the outputs of `writers` whole (None: it
    does): missing, not screwbench's, its summary.json unreadable, its timeseries.csv cut."""
    if not folder.is_dir():
        return "run folder missing"
    if kind_of(folder) != "run":
        return "run folder not screwbench's"
    if "summary" in writers:
        try:
            json.loads((folder / "summary.json").read_text())
        except (OSError, ValueError):
            return "summary.json unreadable"
    if "timeseries" in writers and not table_is_whole(folder / "timeseries.csv"):
        return "timeseries.csv unreadable"
    return None
