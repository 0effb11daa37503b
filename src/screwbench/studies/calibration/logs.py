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
"""

from __future__ import annotations

import csv
import json
import math
from collections.abc import Callable, Sequence
from dataclasses import dataclass
from pathlib import Path
from typing import Any

import numpy as np
import yaml

from screwbench.errors import ConfigError, did_you_mean
from screwbench.scenario.yaml_io import DuplicateKeyError, load_yaml

LOG_COLUMNS = ("time_s", "depth_mm", "fx_n", "fy_n", "fz_n", "mx_nm", "my_nm", "mz_nm")
TIME, DEPTH, FORCE, MOMENT = 0, 1, slice(2, 5), slice(5, 8)  # of the (n, 8) table read
HEADER_KEYS = ("frame", "controller", "label", "notes")
FRAMES = ("tool",)
MIN_ROWS = 20
# A real peg moves back a little (the arm's compliance, stick-slip, a screw's reversals): the
# depth may fall this far below its running maximum; further is not one insertion. CHOSEN: 0.05
# mm refused screwbench's own r/h 2 log (a reversal backed the peg off 0.0502 mm at 11.6 mm).
DEPTH_FALLBACK_MM = 0.5
# Magnitudes no log in the right units has: the cell's F/T sensor reads ~165 N (and a few N m),
# a depth spans at most the hole (60 mm deep in the paper), an insertion takes seconds.
MAX_FORCE_N = 1000.0
MAX_TORQUE_NM = 100.0
MAX_DEPTH_SPAN_MM = 500.0
MIN_DEPTH_SPAN_MM = 0.05
MAX_TIME_SPAN_S = 3600.0

_NO_HEADER = (
    "no header: give the strategy in '# controller:' lines, a side file {stem}.yaml, or a "
    "summary.json beside it"
)
_WRONG_FRAME = (
    "frame {frame!r} is not supported: the wrench must be the environment's wrench on the peg "
    "in the tool frame (origin at the nominal peg tip, z the insertion direction, moments about "
    "the tip, friction against insertion giving fz < 0); convert it and give 'frame: tool'"
)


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
    controller: dict[str, Any]
    label: str

    @property
    def overrides(self) -> tuple[str, ...]:
        """The controller as scenario overrides (`controller.KEY=VALUE`, header order), each
        value written so that `load_scenario`'s YAML parsing reads it back."""
        return tuple(f"controller.{k}={_yaml_value(v)}" for k, v in self.controller.items())

    @property
    def depth_span_mm(self) -> tuple[float, float]:
        """The shallowest and the deepest depth of the log, mm."""
        return float(self.depth_mm.min()), float(self.depth_mm.max())


@dataclass(frozen=True)
class _Table:
    """The log's `LOG_COLUMNS` as read: `values` (n, 8), non-numbers NaN; `cell(i, j)` the
    text or value as in the file; `row(i)` the name of data row i ("line L" or "row N")."""

    values: np.ndarray
    cell: Callable[[int, int], object]
    row: Callable[[int], str]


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
    header, source, label = _find_header(path, comments)
    controller, label = _check_header(header, source, label)
    _check_values(table, path, window_mm)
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


def _read_csv(path: Path) -> tuple[_Table, str | None]:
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
    table = _Table(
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


def _read_parquet(path: Path) -> _Table:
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
    return _Table(values=values, cell=lambda i, j: columns[j].iloc[i], row=lambda i: f"row {i + 1}")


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


# -- the header -------------------------------------------------------------------------------


def _find_header(path: Path, comments: str | None) -> tuple[Any, Path, str]:
    """The header data, the file it came from and the default label (module docstring)."""
    if comments is not None:
        return _load_header(comments, path), path, path.stem
    side = path.with_suffix(".yaml")
    if side.is_file():
        try:
            text = side.read_text(encoding="utf-8-sig")
        except (OSError, UnicodeDecodeError) as exc:
            problem = getattr(exc, "strerror", None) or "not UTF-8 text"
            raise MeasuredLogError(side, "file", f"cannot be read ({problem})") from None
        return _load_header(text, side), side, path.stem
    summary = path.parent / "summary.json"
    if summary.is_file():
        return _header_of_summary(summary), summary, path.resolve().parent.name
    raise MeasuredLogError(path, "header", _NO_HEADER.format(stem=path.stem))


def _load_header(text: str, source: Path) -> Any:
    try:
        return load_yaml(text)
    except DuplicateKeyError as exc:
        raise MeasuredLogError(
            source,
            f"header key {exc.path}",
            f"given twice (lines {exc.first_line} and {exc.second_line})",
        ) from None
    except yaml.YAMLError as exc:
        mark = getattr(exc, "problem_mark", None)
        where = f"header line {mark.line + 1}" if mark is not None else "header"
        problem = getattr(exc, "problem", None) or "cannot be parsed"
        raise MeasuredLogError(source, where, f"not valid YAML ({problem})") from None


def _header_of_summary(summary: Path) -> dict[str, Any]:
    """A run folder's header: its scenario's controller, in the tool frame."""
    try:
        content = json.loads(summary.read_text())
    except (OSError, UnicodeDecodeError, json.JSONDecodeError) as exc:
        raise MeasuredLogError(summary, "file", f"not a readable JSON file ({exc})") from None
    scenario = content.get("scenario") if isinstance(content, dict) else None
    controller = scenario.get("controller") if isinstance(scenario, dict) else None
    if not isinstance(controller, dict):
        raise MeasuredLogError(
            summary, "scenario.controller", "missing: not a screwbench run's summary.json"
        )
    return {"frame": "tool", "controller": controller}


def _check_header(header: Any, source: Path, label: str) -> tuple[dict[str, Any], str]:
    """The controller and label of a header; an error for the first key that is wrong."""
    if not isinstance(header, dict):
        raise MeasuredLogError(
            source, "header", f"must be a mapping of {', '.join(HEADER_KEYS)} (YAML)"
        )
    for key in header:
        if key not in HEADER_KEYS:
            guess = did_you_mean(str(key), HEADER_KEYS)
            hint = f"; did you mean {guess!r}?" if guess else ""
            raise MeasuredLogError(
                source,
                f"header key {key}",
                f"unknown header key {key!r}{hint} (must be one of {', '.join(HEADER_KEYS)})",
            )
    frame = header.get("frame", "tool")
    if frame not in FRAMES:
        raise MeasuredLogError(source, "header key frame", _WRONG_FRAME.format(frame=frame))
    controller = header.get("controller")
    if not isinstance(controller, dict):
        problem = "missing" if controller is None else "must be a mapping"
        raise MeasuredLogError(
            source,
            "header key controller",
            f"{problem}: the strategy and its parameters as scenario keys "
            "(controller: {strategy: screw, r_over_h: 1.0})",
        )
    for key in controller:
        if not isinstance(key, str):
            raise MeasuredLogError(source, f"header key controller.{key}", "must be a name")
    strategy = controller.get("strategy")
    if not isinstance(strategy, str) or not strategy:
        problem = "missing" if strategy is None else "must be the strategy's name"
        raise MeasuredLogError(source, "header key controller.strategy", problem)
    if "label" in header:
        label = header["label"]
        if not isinstance(label, str) or not label.strip():
            raise MeasuredLogError(source, "header key label", f"must be text, got {label!r}")
    return dict(controller), label


def _yaml_value(value: Any) -> str:
    """`value` as an override's YAML text that reads back as `value`."""
    text = _plain(value)
    if isinstance(value, str | list | dict):
        try:
            same = load_yaml(text) == value
        except yaml.YAMLError:
            same = False
        if not same:
            return json.dumps(value, default=str)  # (JSON is YAML: a quoted string reads back)
    return text


def _plain(value: Any) -> str:
    if value is None:
        return "null"
    if isinstance(value, bool):
        return "true" if value else "false"
    if isinstance(value, float) and not math.isfinite(value):
        return ".nan" if math.isnan(value) else ".inf" if value > 0 else "-.inf"
    if isinstance(value, int | float):
        return repr(value)
    if isinstance(value, list | tuple):
        return "[" + ", ".join(_plain(v) for v in value) + "]"
    if isinstance(value, dict):
        return "{" + ", ".join(f"{k}: {_plain(v)}" for k, v in value.items()) + "}"
    return str(value)


# -- the values -------------------------------------------------------------------------------


def _check_values(table: _Table, path: Path, window_mm: tuple[float, float] | None) -> None:
    """An error for the first check the values fail (module docstring), in the order: a
    number in every cell, enough rows, units, time, depth, the window."""
    values = table.values
    bad = np.argwhere(~np.isfinite(values))
    if len(bad):
        i, j = (int(k) for k in bad[0])
        raise MeasuredLogError(
            path,
            f"{table.row(i)}, column {LOG_COLUMNS[j]}",
            f"not a finite number ({str(table.cell(i, j))!r})",
        )
    if len(values) < MIN_ROWS:
        raise MeasuredLogError(
            path, "rows", f"{len(values)} data rows: too short, a log needs at least {MIN_ROWS}"
        )
    _check_units(table, path)
    time_s, depth_mm = values[:, TIME], values[:, DEPTH]
    late = np.flatnonzero(np.diff(time_s) <= 0)
    if len(late):
        i = int(late[0]) + 1
        raise MeasuredLogError(
            path,
            f"{table.row(i)}, column time_s",
            f"time {time_s[i]:g} s is not after the previous row's {time_s[i - 1]:g} s: "
            "time_s must increase strictly",
        )
    deepest_mm = np.maximum.accumulate(depth_mm)
    back = np.flatnonzero(deepest_mm - depth_mm > DEPTH_FALLBACK_MM + 1e-9)
    if len(back):
        i = int(back[0])
        raise MeasuredLogError(
            path,
            f"{table.row(i)}, column depth_mm",
            f"depth {depth_mm[i]:g} mm is {deepest_mm[i] - depth_mm[i]:.3g} mm below its "
            f"maximum so far ({deepest_mm[i]:g} mm): it may fall back at most "
            f"{DEPTH_FALLBACK_MM:g} mm (one insertion a log)",
        )
    if window_mm is not None:
        lo, hi = float(window_mm[0]), float(window_mm[1])
        first, last = float(depth_mm.min()), float(depth_mm.max())
        if last < hi:
            problem = f"depth reaches {last:g} mm: too short for the window [{lo:g}, {hi:g}] mm"
            raise MeasuredLogError(path, "column depth_mm", problem)
        if first > lo:
            problem = f"depth starts at {first:g} mm: inside the window [{lo:g}, {hi:g}] mm"
            raise MeasuredLogError(path, "column depth_mm", problem)


def _check_units(table: _Table, path: Path) -> None:
    """An error if a column's magnitudes show another unit than the format's."""
    values = table.values
    for part, limit, problem in (
        (FORCE, MAX_FORCE_N, "forces must be in N (the sensor range is ~165 N)"),
        (MOMENT, MAX_TORQUE_NM, "torques must be in N m"),
    ):
        big = np.argwhere(np.abs(values[:, part]) > limit)
        if len(big):
            i, j = int(big[0][0]), int(big[0][1]) + part.start
            unit = "mN or another unit" if part is FORCE else "N mm"
            raise MeasuredLogError(
                path,
                f"{table.row(i)}, column {LOG_COLUMNS[j]}",
                f"{values[i, j]:g} looks like {unit}: {problem}",
            )
    depth_mm, time_s = values[:, DEPTH], values[:, TIME]
    span_mm = float(np.ptp(depth_mm))
    if span_mm > MAX_DEPTH_SPAN_MM:
        problem = f"depth_mm spans {span_mm:g}: looks like um, depth must be in mm"
        raise MeasuredLogError(path, "column depth_mm", problem)
    if span_mm < MIN_DEPTH_SPAN_MM:
        problem = (
            f"depth_mm spans {span_mm:g}: looks like metres, depth must be in mm"
            if np.any(depth_mm != 0)
            else "0 throughout: the log records no insertion"
        )
        raise MeasuredLogError(path, "column depth_mm", problem)
    span_s = float(np.ptp(time_s))
    if span_s > MAX_TIME_SPAN_S:
        problem = f"time_s spans {span_s:g} s: looks like ms, time must be in s"
        raise MeasuredLogError(path, "column time_s", problem)
