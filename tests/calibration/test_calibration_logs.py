"""The measured-log format (`calibration.logs`): good logs read back as written, with
their header's controller as overrides the scenario loader reads; every bad log is one line
naming the file and the line, row, column or header key."""

from __future__ import annotations

import json
from pathlib import Path

import numpy as np
import pandas as pd
import pytest

import screwbench as sb
from conftest import SCENARIOS
from screwbench.calibration.logs import (
    LOG_COLUMNS,
    MeasuredLog,
    MeasuredLogError,
    read_log,
)
from screwbench.errors import EXIT_USAGE, ConfigError
from screwbench.outputs.run_folder import write_run
from screwbench.scenario.yaml_io import load_yaml
from screwbench.sim.result import COLUMNS, WRENCH

TABLE5 = str(SCENARIOS / "table5.yaml")
HEADER = ["# frame: tool", "# controller:", "#   strategy: screw", "#   r_over_h: 1.5"]
SIDE = "controller:\n  strategy: screw\n  r_over_h: 1.5\n"
N = 40


def table(n: int = N) -> np.ndarray:
    """A plausible log: 12 ms periods, the depth from -1 mm down 0.1 mm a period, small
    forces (fz against the insertion) and moments."""
    k = np.arange(n, dtype=float)
    rng = np.random.default_rng(0)
    wrench = rng.normal(0.0, [0.5, 0.5, 2.0, 0.01, 0.01, 0.002], size=(n, 6))
    wrench[:, 2] -= 10.0
    return np.column_stack([0.012 * (k + 1), -1.0 + 0.1 * k, wrench])


def write_csv(path, values=None, header=HEADER, columns=LOG_COLUMNS, cells=None):
    """A CSV log; `cells` {(data row, column name): text} replaces cells (0-based rows)."""
    values = table() if values is None else values
    rows = [[repr(float(v)) for v in row] for row in values]
    for (i, name), text in (cells or {}).items():
        rows[i][list(columns).index(name)] = text
    lines = [*header, ",".join(columns), *(",".join(r) for r in rows)]
    path.write_text("\n".join(lines) + "\n")
    return path


def write_parquet(path, values=None, columns=LOG_COLUMNS, side=SIDE):
    frame = pd.DataFrame(table() if values is None else values, columns=list(columns))
    frame.to_parquet(path)
    if side is not None:
        path.with_suffix(".yaml").write_text(side)
    return path


def error_of(path, **kwargs) -> str:
    with pytest.raises(MeasuredLogError) as info:
        read_log(path, **kwargs)
    message = str(info.value)
    assert len(message.splitlines()) == 1 and "Traceback" not in message, message
    return message


def test_a_csv_with_a_comment_header_reads_back_as_written(tmp_path):
    values = table()
    extra = np.column_stack([values, np.zeros(N)])  # an extra column, ignored
    path = write_csv(tmp_path / "cell_a.csv", extra, columns=(*LOG_COLUMNS, "grip_slip_deg"))
    log = read_log(path, window_mm=(0.5, 2.0))
    np.testing.assert_array_equal(log.time_s, values[:, 0])
    np.testing.assert_array_equal(log.depth_mm, values[:, 1])
    np.testing.assert_array_equal(log.wrench, values[:, 2:])
    assert log.controller == {"strategy": "screw", "r_over_h": 1.5}
    assert log.overrides == ("controller.strategy=screw", "controller.r_over_h=1.5")
    assert log.label == "cell_a" and log.path == path
    assert log.depth_span_mm == (-1.0, pytest.approx(2.9))
    assert not log.wrench.flags.writeable


def test_a_csv_with_a_side_file_and_a_label(tmp_path):
    path = write_csv(tmp_path / "run7.csv", header=[])
    side = "label: cell A, run 7\nnotes: [anything]\ncontroller: {strategy: linear}\n"
    (tmp_path / "run7.yaml").write_text(side)
    log = read_log(path)
    assert log.controller == {"strategy": "linear"} and log.label == "cell A, run 7"


def test_the_comment_header_wins_over_a_side_file(tmp_path):
    path = write_csv(tmp_path / "log.csv")
    (tmp_path / "log.yaml").write_text("controller: {strategy: linear}\n")
    assert read_log(path).controller["strategy"] == "screw"


def test_a_parquet_log_with_a_side_file_reads_back_as_written(tmp_path):
    values = table()
    log = read_log(write_parquet(tmp_path / "log.parquet", values))
    np.testing.assert_array_equal(log.time_s, values[:, 0])
    np.testing.assert_array_equal(log.depth_mm, values[:, 1])
    np.testing.assert_array_equal(log.wrench, values[:, 2:])
    assert log.overrides == ("controller.strategy=screw", "controller.r_over_h=1.5")


def test_the_overrides_read_back_through_the_scenario_loader(tmp_path):
    log = read_log(write_csv(tmp_path / "log.csv"))
    scenario = sb.load_scenario(TABLE5, list(log.overrides))
    assert scenario.controller.strategy == "screw"
    assert scenario.to_dict()["controller"]["r_over_h"] == 1.5


@pytest.mark.parametrize(
    "value",
    ["screw", "1.0", "true", "a: b", "x, y", 2, 1.5, 1e-05, 1e16, True, None, [0, -50.0], []],
)
def test_an_override_value_reads_back_as_yaml(value):
    log = MeasuredLog(
        path=Path("log.csv"),
        time_s=np.zeros(1),
        depth_mm=np.zeros(1),
        wrench=np.zeros((1, 6)),
        controller={"k": value},
        label="x",
    )
    (override,) = log.overrides
    assert override.startswith("controller.k=")
    assert load_yaml(override.partition("=")[2]) == value


def test_a_screwbench_run_folder_is_a_log(tmp_path):
    """screwbench's own timeseries.csv and summary.json: the run's controller, its wrench."""
    scenario = sb.load_scenario(
        TABLE5, ["run.depth_mm=3", "run.window_mm=[1, 2]", "controller.strategy=screw"]
    )
    result = sb.run_scenario(scenario)
    folder = tmp_path / "screw_run"
    write_run(result, folder, ["summary", "timeseries"])
    log = read_log(folder / "timeseries.csv", window_mm=(1.0, 2.0))
    assert log.controller == result.summary.scenario["controller"]
    assert log.controller["strategy"] == "screw" and log.label == "screw_run"
    np.testing.assert_allclose(log.wrench, result.table[:, WRENCH], rtol=1e-9, atol=1e-12)
    np.testing.assert_allclose(log.depth_mm, result.table[:, COLUMNS.index("depth_mm")])
    again = sb.load_scenario(TABLE5, list(log.overrides))
    assert again.to_dict()["controller"] == log.controller


def test_the_error_is_a_one_line_config_error_with_its_parts(tmp_path):
    path = write_csv(tmp_path / "log.csv", cells={(5, "fz_n"): "nan"})
    with pytest.raises(ConfigError) as info:
        read_log(path)
    exc = info.value
    assert isinstance(exc, MeasuredLogError) and exc.exit_code == EXIT_USAGE
    assert (exc.file, exc.where, exc.problem) == (
        path,
        "line 11, column fz_n",
        "not a finite number ('nan')",
    )
    assert str(exc) == f"{path}: line 11, column fz_n: not a finite number ('nan')"


def test_a_bad_cell_is_named_by_its_line_counting_the_header(tmp_path):
    # 4 header lines, the column line on line 5: data row i (0-based) is on line i + 6.
    for row, text in ((0, "inf"), (17, "abc"), (33, "")):
        path = write_csv(tmp_path / "log.csv", cells={(row, "mx_nm"): text})
        expected = f"{path}: line {row + 6}, column mx_nm: not a finite number ({text!r})"
        assert error_of(path) == expected
    path = write_csv(tmp_path / "bare.csv", header=[], cells={(9, "depth_mm"): "nan"})
    (tmp_path / "bare.yaml").write_text(SIDE)
    assert error_of(path).startswith(f"{path}: line 11, column depth_mm: not a finite")


def test_a_bad_parquet_cell_is_named_by_its_row(tmp_path):
    values = table()
    values[12, 4] = np.nan
    path = write_parquet(tmp_path / "log.parquet", values)
    assert error_of(path) == f"{path}: row 13, column fz_n: not a finite number ('nan')"


def fallen(values, row, back_mm):
    values = values.copy()
    values[row:, 1] = values[row - 1, 1] - back_mm + 0.1 * np.arange(len(values) - row)
    return values


def scaled(column, factor):
    values = table()
    values[:, column] *= factor
    return values


def planted(row, name, value):
    values = table()
    values[row, LOG_COLUMNS.index(name)] = value
    return values


def late(values, row):
    values = values.copy()
    values[row, 0] = values[row - 1, 0]
    return values


# (name, columns, values, where and problem expected after "FILE: ")
BAD_TABLES = [
    ("Fz", ("time_s", "depth_mm", "fx_n", "fy_n", "Fz", "mx_nm", "my_nm", "mz_nm"), None,
     "column fz_n: missing; did you mean 'Fz'? (a measured log needs the columns time_s, "
     "depth_mm, fx_n, fy_n, fz_n, mx_nm, my_nm, mz_nm; others are ignored)"),
    ("fz_N", ("time_s", "depth_mm", "fx_n", "fy_n", "fz_N", "mx_nm", "my_nm", "mz_nm"), None,
     "column fz_n: missing; did you mean 'fz_N'?"),
    ("no_time", ("t", "depth_mm", "fx_n", "fy_n", "fz_n", "mx_nm", "my_nm", "mz_nm"), None,
     "column time_s: missing (a measured log needs"),
    ("twice", ("time_s", "depth_mm", "fx_n", "fy_n", "fz_n", "mx_nm", "my_nm", "fz_n"), None,
     "column fz_n: given twice (columns 5 and 8)"),
    ("late", LOG_COLUMNS, late(table(), 25),
     "line 31, column time_s: time 0.3 s is not after the previous row's 0.3 s: time_s must "
     "increase strictly"),
    ("back", LOG_COLUMNS, fallen(table(), 20, 0.6),
     "line 26, column depth_mm: depth 0.3 mm is 0.6 mm below its maximum so far (0.9 mm): "
     "it may fall back at most 0.5 mm"),
    ("mN", LOG_COLUMNS, planted(12, "fz_n", -11120.0),
     "line 18, column fz_n: -11120 looks like mN or another unit: forces must be in N (the "
     "sensor range is ~165 N)"),
    ("Nmm", LOG_COLUMNS, planted(30, "mz_nm", 450.0),
     "line 36, column mz_nm: 450 looks like N mm: torques must be in N m"),
    ("Nmm-lever", LOG_COLUMNS, planted(30, "mx_nm", 20.0),  # 20 N m against 13.8 N at most
     "line 36, column mx_nm: 20 with forces of at most 13.8 N is a lever of more than 0.5 m: "
     "looks like N mm, torques must be in N m"),
    ("um", LOG_COLUMNS, scaled(1, 1000.0),
     "column depth_mm: depth_mm spans 3900: looks like um, depth must be in mm"),
    ("m", LOG_COLUMNS, scaled(1, 1e-3),
     "column depth_mm: depth_mm spans 0.0039: looks like metres, depth must be in mm"),
    ("zero", LOG_COLUMNS, scaled(1, 0.0), "column depth_mm: 0 throughout"),
    ("ms", LOG_COLUMNS, scaled(0, 1e4),
     "column time_s: time_s spans 4680 s: looks like ms, time must be in s"),
    ("short", LOG_COLUMNS, table(19), "rows: 19 data rows: too short, a log needs at least 20"),
]  # fmt: skip


def check_message(message, path, expected):
    """`expected`: the message after "FILE: ", or (its start, parts it holds)."""
    parts = expected if isinstance(expected, tuple) else (expected,)
    assert message.startswith(f"{path}: {parts[0]}"), message
    assert all(part in message for part in parts), message


@pytest.mark.parametrize(
    ("name", "columns", "values", "expected"), BAD_TABLES, ids=[c[0] for c in BAD_TABLES]
)
def test_a_bad_csv_table_is_refused_naming_where(tmp_path, name, columns, values, expected):
    path = write_csv(tmp_path / f"{name}.csv", values, columns=columns)
    check_message(error_of(path), path, expected)


@pytest.mark.parametrize(
    ("name", "columns", "values", "expected"), BAD_TABLES[:3], ids=[c[0] for c in BAD_TABLES[:3]]
)
def test_a_bad_parquet_table_is_refused_naming_where(tmp_path, name, columns, values, expected):
    path = write_parquet(tmp_path / f"{name}.parquet", values, columns=columns)
    check_message(error_of(path), path, expected)


def test_a_log_at_the_limits_is_accepted(tmp_path):
    values = fallen(table(), 20, 0.5)  # falls back just the 0.5 mm allowed
    values[3, 2], values[4, 5] = 999.0, -99.0  # forces below 1000 N, moments below 100 N m
    log = read_log(write_csv(tmp_path / "log.csv", values[:20]))
    assert len(log.time_s) == 20


def test_a_window_the_log_does_not_cover_is_refused(tmp_path):
    path = write_csv(tmp_path / "log.csv")
    assert error_of(path, window_mm=(1.0, 3.0)) == (
        f"{path}: column depth_mm: depth reaches 2.9 mm: too short for the window [1, 3] mm"
    )
    assert error_of(path, window_mm=(-2.0, 1.0)).startswith(
        f"{path}: column depth_mm: depth starts at -1 mm"
    )
    with pytest.raises(ConfigError, match="window_mm: must be"):
        read_log(path, window_mm=(2.0, 1.0))


@pytest.mark.parametrize(
    ("text", "expected"),
    [
        ("", "file: empty"),
        ("# controller: {strategy: screw}\n", "line 1: no column line after the '#' header"),
        ("time_s;depth_mm;fx_n\n1;2;3\n", "line 1: not CSV: the column line has no commas"),
        (",".join(LOG_COLUMNS) + "\n1,2,3\n", "line 2: 3 fields, the column line (line 1) has 8"),
    ],
)
def test_an_empty_or_foreign_file_is_refused(tmp_path, text, expected):
    path = tmp_path / "log.csv"
    path.write_text(text)
    assert error_of(path).startswith(f"{path}: {expected}")


def test_a_binary_file_or_a_missing_one_is_refused(tmp_path):
    path = tmp_path / "log.csv"
    path.write_bytes(b"\x89PNG\r\n\x1a\n\xff\xfe")
    assert (
        error_of(path)
        == f"{path}: file: not a CSV text file (not UTF-8; a Parquet log needs '.parquet')"
    )
    assert error_of(tmp_path / "none.csv").startswith(
        f"{tmp_path / 'none.csv'}: file: cannot be read"
    )
    fake = tmp_path / "log.parquet"
    fake.write_text("time_s,depth_mm\n")
    assert error_of(fake).startswith(f"{fake}: file: not a Parquet file (")


def test_a_log_without_a_header_is_refused(tmp_path):
    path = write_csv(tmp_path / "trial3.csv", header=[])
    assert error_of(path) == (
        f"{path}: header: no header: give the strategy in '# controller:' lines, a side file "
        "trial3.yaml, or a summary.json beside it"
    )


BAD_HEADERS = [
    (["# frame: world", "# controller: {strategy: screw}"],
     "header key frame: frame 'world' is not supported: the wrench must be the environment's "
     "wrench on the peg in the tool frame (origin at the nominal peg tip, z the insertion "
     "direction, moments about the tip, friction against insertion giving fz < 0)"),
    (["# contoller: {strategy: screw}"],
     "header key contoller: unknown header key 'contoller'; did you mean 'controller'? (must be "
     "one of frame, controller, label, notes)"),
    (["# frame: tool"], "header key controller: missing: the strategy and its parameters"),
    (["# controller: screw"], "header key controller: must be a mapping"),
    (["# controller: {r_over_h: 1.0}"], "header key controller.strategy: missing"),
    (["# label: 7", "# controller: {strategy: screw}"], "header key label: must be text, got 7"),
    (["# controller:", "#   strategy: screw", "#   r_over_h: 1.0", "#   strategy: linear"],
     "header key controller.strategy: given twice (lines 2 and 4)"),
    (["# controller: {strategy: screw", "# label: x"], "header line 2: not valid YAML ("),
    (["# just a note"], "header: must be a mapping of frame, controller, label, notes"),
]  # fmt: skip


@pytest.mark.parametrize(("header", "expected"), BAD_HEADERS)
def test_a_bad_comment_header_is_refused_naming_its_key(tmp_path, header, expected):
    path = write_csv(tmp_path / "log.csv", header=header)
    message = error_of(path)
    assert message.startswith(f"{path}: {expected}"), message


def test_a_bad_side_file_or_summary_is_named(tmp_path):
    path = write_parquet(
        tmp_path / "log.parquet", side="controller: {strategy: screw}\nfram: tool\n"
    )
    side = tmp_path / "log.yaml"
    assert error_of(path).startswith(
        f"{side}: header key fram: unknown header key 'fram'; did you mean 'frame'?"
    )
    side.unlink()
    summary = tmp_path / "summary.json"
    summary.write_text(json.dumps({"status": "inserted"}))
    assert (
        error_of(path)
        == f"{summary}: scenario.controller: missing: not a screwbench run's summary.json"
    )
    summary.write_text("{")
    assert error_of(path).startswith(f"{summary}: file: not a readable JSON file")


def test_the_error_survives_pickling(tmp_path):
    import pickle

    exc = MeasuredLogError(tmp_path / "log.csv", "line 3, column fz_n", "not a finite number")
    again = pickle.loads(pickle.dumps(exc))
    assert str(again) == str(exc) and again.where == exc.where and again.file == exc.file
