"""What the measured-log reader's modules share (`logs` reads, `log_header` and `log_checks`
check): the columns `LOG_COLUMNS` and their slices, the table as read (`LogTable`) and the
error every problem raises (`MeasuredLogError`). The format is `logs`' module docstring.
"""

from __future__ import annotations

from collections.abc import Callable
from dataclasses import dataclass
from pathlib import Path

import numpy as np

from screwbench.errors import ConfigError

LOG_COLUMNS = ("time_s", "depth_mm", "fx_n", "fy_n", "fz_n", "mx_nm", "my_nm", "mz_nm")
TIME, DEPTH, FORCE, MOMENT = 0, 1, slice(2, 5), slice(5, 8)  # of the (n, 8) table read


class MeasuredLogError(ConfigError):
    """A measured log that cannot be used: str(exc) is "FILE: WHERE: PROBLEM" on one line,
    WHERE naming the row (the file's line number for CSV, "row N" for Parquet, 1-based data
    rows), the column or the header key.

    Args:
        file: the file at fault (the log, or the side file or summary.json giving its header).
        where: where in it.
        problem: what is wrong, and where it can, the fix.
    """

    def __init__(self, file: str | Path, where: str, problem: str) -> None:
        self.file = Path(file)
        self.where = where
        super().__init__(where, problem)
        self.args = (f"{file}: {where}: {problem}",)

    def __str__(self) -> str:
        return str(self.args[0])

    def __reduce__(self) -> tuple[type, tuple[Path, str, str]]:  # (pickled by process pools)
        return type(self), (self.file, self.where, self.problem)


@dataclass(frozen=True)
class LogTable:
    """The log's `LOG_COLUMNS` as read: `values` (n, 8), non-numbers NaN; `cell(i, j)` the
    text or value as in the file; `row(i)` the name of data row i ("line L" or "row N")."""

    values: np.ndarray
    cell: Callable[[int, int], object]
    row: Callable[[int], str]
