"""A measured insertion log (`MeasuredLog`, read by `read_log`): what `screwbench calibrate`
fits a scenario to.

A log is a CSV or a Parquet file (`.parquet`) with the columns `LOG_COLUMNS` (others are
ignored, so screwbench's own timeseries.csv is a log): the time in s, the tip depth below the
hole's chamfer bottom in mm, and the wrench of the environment on the peg in the tool frame
(origin at the nominal peg tip, z the insertion direction, moments about the tip: friction
against the insertion gives fz < 0) in N and N m. Its header says which strategy ran, with
which parameters (scenario file keys, file units); the first of these found is it:

1. CSV only: the file's leading `#` lines, a YAML mapping once `# ` (or `#`) is stripped;
2. a side file `<stem>.yaml` beside the log;
3. a screwbench run folder's `summary.json` beside the log: its scenario's `controller`.

Header keys: `controller` (required, a mapping with `strategy`), `frame` (only `tool`),
`label` (text), `notes` (ignored). Every problem raises `MeasuredLogError`, one line naming the
file and where in it (the CSV line, the Parquet row, the column or the header key). The
format is docs/calibration.md, "The measured-log format".

The header is found and checked in `log_header`, the values in `log_checks`; the columns, the
table as read and `MeasuredLogError` are in `log_table`. Their public names import from here.
"""

from __future__ import annotations

import csv
import math
from collections.abc import Sequence
from dataclasses import dataclass
from pathlib import Path

import numpy as np

from screwbench.calibration.log_checks import (
    DEPTH_FALLBACK_MM,
    MAX_DEPTH_SPAN_MM,
    MAX_FORCE_N,
    MAX_TIME_SPAN_S,
    MAX_TORQUE_NM,
    MIN_DEPTH_SPAN_MM,
    MIN_ROWS,
    check_values,
)
from screwbench.calibration.log_header import (
    FRAMES,
    HEADER_KEYS,
    check_header,
    find_header,
    yaml_value,
)
from screwbench.calibration.log_table import (
    DEPTH,
    FORCE,
    LOG_COLUMNS,
    MOMENT,
    TIME,
    LogTable,
    MeasuredLogError,
)
from screwbench.errors import ConfigError, did_you_mean
from screwbench.json_types import JsonObject

__all__ = [
    "DEPTH",
    "DEPTH_FALLBACK_MM",
    "FORCE",
    "FRAMES",
    "HEADER_KEYS",
    "LOG_COLUMNS",
    "MAX_DEPTH_SPAN_MM",
    "MAX_FORCE_N",
    "MAX_TIME_SPAN_S",
    "MAX_TORQUE_NM",
    "MIN_DEPTH_SPAN_MM",
    "MIN_ROWS",
    "MOMENT",
    "TIME",
    "MeasuredLog",
    "MeasuredLogError",
    "read_log",
]


@dataclass(frozen=True, kw_only=True, eq=False)
class MeasuredLog:
    """One measured insertion (module docstring); arrays are read-only.

    Attributes:
        path: the log file.
        time_s: (n,) time, s, strictly increasing.
        depth_mm: (n,) tip depth below the hole's chamfer bottom, mm.
        wrench: (n, 6) fx_n, fy_n, fz_n, mx_nm, my_nm, mz_nm: the environment on the peg, tool
            frame, at the tip.
        controller: the header's controller mapping (scenario file keys and units), in order.
        label: the header's `label`, else the file's stem (a run folder's name for a
            summary.json header).
    """

    path: Path
    time_s: np.ndarray
    depth_mm: np.ndarray
    wrench: np.ndarray
    controller: JsonObject
    label: str

    @property
    def overrides(self) -> tuple[str, ...]:
        """The controller as scenario overrides (`controller.KEY=VALUE`, header order), each
        value written so that `load_scenario`'s YAML parsing reads it back."""
        return tuple(f"controller.{k}={yaml_value(v)}" for k, v in self.controller.items())

    @property
    def depth_span_mm(self) -> tuple[float, float]:
        """The shallowest and the deepest depth of the log, mm."""
        return float(self.depth_mm.min()), float(self.depth_mm.max())


def read_log(path: str | Path, *, window_mm: tuple[float, float] | None = None) -> MeasuredLog:
    """Read and check a measured log (module docstring).

    Args:
        path: a CSV file, or a Parquet file (`.parquet`).
        window_mm: the depth window a calibration compares over: the log must cover it.

    Returns:
        The log, with its header's controller.

    Raises:
        MeasuredLogError: a file that cannot be read or used (the message names where).
        ConfigError: `window_mm` not [lo, hi] with lo < hi.
    """
    path = Path(path)
    if window_mm is not None and not float(window_mm[0]) < float(window_mm[1]):
        raise ConfigError("window_mm", f"must be [lo, hi] with lo < hi, got {list(window_mm)}")
    if path.suffix.lower() == ".parquet":
        table, comments = _read_parquet(path), None
    else:
        table, comments = _read_csv(path)
    header, source, label = find_header(path, comments)
    controller, label = check_header(header, source, label)
    check_values(table, path, window_mm)
    values = table.values.copy()
    values.setflags(write=False)
    return MeasuredLog(
        path=path,
        time_s=values[:, TIME],
        depth_mm=values[:, DEPTH],
        wrench=values[:, FORCE.start : MOMENT.stop],
        controller=controller,
        label=label,
    )


# -- reading the table ------------------------------------------------------------------------


def _read_csv(path: Path) -> tuple[LogTable, str | None]:
    """The table and the YAML text of the leading `#` lines (None if there are none)."""
    try:
        text = path.read_bytes().decode("utf-8-sig")
    except OSError as exc:
        raise MeasuredLogError(path, "file", f"cannot be read ({exc.strerror})") from None
    except UnicodeDecodeError:
        raise MeasuredLogError(
            path, "file", "not a CSV text file (not UTF-8; a Parquet log needs '.parquet')"
        ) from None
    lines = text.splitlines()
    if not text.strip():
        raise MeasuredLogError(path, "file", "empty")
    start = 0
    while start < len(lines) and (lines[start].startswith("#") or not lines[start].strip()):
        start += 1
    comments = "\n".join(_uncomment(line) for line in lines[:start])
    if start == len(lines):
        raise MeasuredLogError(path, f"line {start}", "no column line after the '#' header")
    names = [name.strip() for name in next(csv.reader([lines[start]]))]
    if len(names) < 2:
        raise MeasuredLogError(
            path,
            f"line {start + 1}",
            f"not CSV: the column line has no commas (expected {','.join(LOG_COLUMNS)},...)",
        )
    index = _column_index(names, path)
    cells: list[list[str]] = []
    line_of: list[int] = []
    for offset, fields in enumerate(csv.reader(lines[start + 1 :])):
        line = start + 2 + offset
        if not fields or not "".join(fields).strip():
            continue  # (a blank line)
        if len(fields) != len(names):
            raise MeasuredLogError(
                path,
                f"line {line}",
                f"{len(fields)} fields, the column line (line {start + 1}) has {len(names)}",
            )
        cells.append([fields[i] for i in index])
        line_of.append(line)
    table = LogTable(
        values=_numbers(cells),
        cell=lambda i, j: cells[i][j],
        row=lambda i: f"line {line_of[i]}",
    )
    return table, comments if comments.strip() else None


def _uncomment(line: str) -> str:
    return line[2:] if line.startswith("# ") else line[1:] if line.startswith("#") else line


def _numbers(cells: list[list[str]]) -> np.ndarray:
    """The cells as floats, (n, 8); a cell that is not a number NaN."""
    if not cells:
        return np.empty((0, len(LOG_COLUMNS)))
    try:
        return np.array(cells, dtype=float)
    except ValueError:
        return np.array([[_number(c) for c in row] for row in cells])


def _number(text: str) -> float:
    try:
        return float(text)
    except ValueError:
        return math.nan


def _read_parquet(path: Path) -> LogTable:
    import pandas as pd  # a declared dependency (with pyarrow), imported only for Parquet

    try:
        frame = pd.read_parquet(path)
    except OSError as exc:
        raise MeasuredLogError(path, "file", f"cannot be read ({exc.strerror})") from None
    except Exception as exc:  # (pyarrow's errors for a file that is not Parquet)
        first = str(exc).strip().splitlines()[0] if str(exc).strip() else type(exc).__name__
        raise MeasuredLogError(path, "file", f"not a Parquet file ({first})") from None
    names = [str(c) for c in frame.columns]
    index = _column_index(names, path)
    columns = [frame.iloc[:, i] for i in index]
    values = np.column_stack(
        [pd.to_numeric(c, errors="coerce").to_numpy(dtype=float) for c in columns]
    ).reshape(len(frame), len(LOG_COLUMNS))
    return LogTable(
        values=values, cell=lambda i, j: columns[j].iloc[i], row=lambda i: f"row {i + 1}"
    )


def _column_index(names: Sequence[str], path: Path) -> list[int]:
    """The position of each of `LOG_COLUMNS` among `names`; a missing one is an error naming
    the closest present column (case-insensitive)."""
    index = []
    for name in LOG_COLUMNS:
        found = [i for i, n in enumerate(names) if n == name]
        if len(found) > 1:
            shown = " and ".join(str(i + 1) for i in found)
            raise MeasuredLogError(path, f"column {name}", f"given twice (columns {shown})")
        if not found:
            others = {n.lower(): n for n in names if n not in LOG_COLUMNS}
            guess = did_you_mean(name, others)
            hint = f"; did you mean {others[guess]!r}?" if guess else ""
            raise MeasuredLogError(
                path,
                f"column {name}",
                f"missing{hint} (a measured log needs the columns {', '.join(LOG_COLUMNS)}; "
                "others are ignored)",
            )
        index.append(found[0])
    return index
