"""Shared fixtures and constants: cells are cached per configuration (building one takes ~20
ms, but tests reuse them across modules; nothing that steps or places a peg writes a cell's
model, each has a `cell.run_state.RunState` of its own); `SCENARIOS` is the shipped scenarios
folder."""

from __future__ import annotations

import contextlib
import functools
import io
import os
import subprocess
import sys
from pathlib import Path

import pytest

from screwbench import CellConfig, build_cell
from screwbench.cell.check import ideal_config

SCENARIOS = Path(__file__).resolve().parents[1] / "scenarios"
# Linear and r/h 1 over the first 3 mm of Table 5 (~0.5 s a run): short runs for CLI tests.
SHORT_TABLE5_GRID = [
    "--param",
    "controller.r_over_h=0,1",
    "--param",
    "run.depth_mm=3",
    "--param",
    "run.window_mm=[0,3]",
]
SWEEP_FILES = frozenset({"jam_rate.yaml", "jam_rate_table5.yaml", "robustness.yaml"})


@functools.cache
def cached_cell(config: CellConfig):
    return build_cell(config)


@pytest.fixture(scope="session")
def irb_cell():
    """The ideal cell: IRB 1200-5/0.9, the paper's clearance-fit peg and hole, isotropic
    friction, an ideal sensor (`cell.check.ideal_config`)."""
    return cached_cell(ideal_config("irb1200_5_09"))


def run_cli(
    *args: str, cwd: Path, env: dict | None = None, timeout: float = 600, process: bool = False
) -> subprocess.CompletedProcess:
    """`screwbench ARGS` as a user runs it, its output captured (text): in this process
    (`cli.main` from `cwd`, stdout and stderr redirected: no interpreter start-up per call), or
    with `process` (or an `env`) in a subprocess of its own, as a shell starts it."""
    if process or env is not None:
        return subprocess.run(
            [sys.executable, "-m", "screwbench", *args],
            cwd=cwd,
            capture_output=True,
            text=True,
            timeout=timeout,
            env=env,
        )
    from screwbench.cli import main

    out, err, before = io.StringIO(), io.StringIO(), os.getcwd()
    os.chdir(cwd)
    try:
        with contextlib.redirect_stdout(out), contextlib.redirect_stderr(err):
            try:
                code = main(list(args))
            except SystemExit as exc:  # argparse: --help, --version, usage errors
                code = exc.code if isinstance(exc.code, int) else 1
    finally:
        os.chdir(before)
    return subprocess.CompletedProcess(list(args), code, out.getvalue(), err.getvalue())


def one_line_error(result) -> str:
    """The stderr of a refused command, checked to be exit 2 and one line, no traceback."""
    assert result.returncode == 2, (result.returncode, result.stderr)
    err = result.stderr.strip()
    assert len(err.splitlines()) == 1 and "Traceback" not in err, err
    return err


SHORT = ["run.depth_mm=2", "run.window_mm=[0,2]"]  # a 2 mm insertion: a run in ~0.2 s


@pytest.fixture(scope="session")
def baseline(tmp_path_factory):
    """A recorded Table 5 baseline (linear and r/h 1, 2 repeats): the baseline and check tests
    share it (their modules run on one worker: `xdist_group("baseline")`)."""
    folder = tmp_path_factory.mktemp("baseline")
    result = run_cli(
        "baseline",
        str(SCENARIOS / "table5.yaml"),
        "--param",
        "controller.r_over_h=0,1",
        "--repeats",
        "2",
        "--workers",
        "2",
        "--out",
        "bl.json",
        cwd=folder,
    )
    assert result.returncode == 0, result.stderr
    return folder / "bl.json"
