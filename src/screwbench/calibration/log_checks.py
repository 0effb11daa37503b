"""The checks of a measured log's values (`check_values`): a finite number in every cell,
enough rows, the format's units, time increasing, one insertion's depth, the window covered;
and the limits they use. The format is `logs`' module docstring.
"""

from __future__ import annotations

from pathlib import Path

import numpy as np

from screwbench.calibration.log_table import (
    DEPTH,
    FORCE,
    LOG_COLUMNS,
    MOMENT,
    TIME,
    LogTable,
    MeasuredLogError,
)

MIN_ROWS = 20
# A log's largest moment is at most its largest force times this lever plus a floor (N m):
# moments in N mm are 1000x, a lever of metres. CHOSEN: 0.5 m is 6x an 80 mm peg's length (an
# interference fit's friction torque over its axial force is ~0.06 m); the floor is ~15x a
# sensor's torque noise.
MAX_LEVER_M = 0.5
MOMENT_FLOOR_NM = 0.05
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


def check_values(table: LogTable, path: Path, window_mm: tuple[float, float] | None) -> None:
    """Check a log's values, in the order: a number in every cell, enough rows (`MIN_ROWS`),
    units, time, depth, the window.

    Args:
        table: the log's table, as read.
        path: the log file (named by the errors).
        window_mm: the depth window the log must cover, or None.

    Raises:
        MeasuredLogError: for the first check the values fail.
    """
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


def _check_units(table: LogTable, path: Path) -> None:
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
    largest_moment = float(np.abs(values[:, MOMENT]).max(initial=0.0))
    largest_force = float(np.abs(values[:, FORCE]).max(initial=0.0))
    if largest_moment > MAX_LEVER_M * largest_force + MOMENT_FLOOR_NM:
        row, column = divmod(int(np.argmax(np.abs(values[:, MOMENT]))), 3)
        column += MOMENT.start
        raise MeasuredLogError(
            path,
            f"{table.row(row)}, column {LOG_COLUMNS[column]}",
            f"{values[row, column]:g} with forces of at most "
            f"{largest_force:.3g} N is a lever of more than {MAX_LEVER_M:g} m: looks like N mm, "
            "torques must be in N m",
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
