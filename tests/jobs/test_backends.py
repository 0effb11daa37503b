"""Where a sweep runs (`jobs.backends`): a bad scheduler or two backends are refused
before anything is written."""

from __future__ import annotations

from conftest import SCENARIOS, one_line_error, run_cli

SWEEP20 = [
    "sweep",
    str(SCENARIOS / "table5.yaml"),
    "--param",
    "controller.r_over_h=0,1",
    "--repeats",
    "10",
]


def test_a_bad_scheduler_or_two_backends_are_refused_before_anything_is_written(tmp_path):
    sweep = [*SWEEP20[:4], "--out", "sw"]
    err = one_line_error(run_cli(*sweep, "--scheduler", "notaurl", cwd=tmp_path))
    assert err.startswith("screwbench: --scheduler: 'notaurl' is not tcp://HOST:PORT")
    both = run_cli(*sweep, "--workers", "2", "--dask-local", "2", cwd=tmp_path)
    assert both.returncode == 2 and "not allowed with argument" in both.stderr
    assert not (tmp_path / "sw").exists()
