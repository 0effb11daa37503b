"""`compare` divides runs of one cell only (`studies.compare.check_comparable`): runs whose
settings differ beyond their strategy, speed and seed are refused, naming what differs."""

from __future__ import annotations

from pathlib import Path

import pytest

from screwbench.errors import ConfigError
from screwbench.outputs.plots import setting_differences
from screwbench.sim.summary import RunSummary
from screwbench.studies.compare import RunRecord, write_comparison


def _record(name, strategy, k, friction=0.15, seed=0, speed=1.0, diameter=30.0):
    summary = {
        "scenario": {
            "name": name,
            "cell": {"friction": friction, "hole_diameter_mm": diameter},
            "controller": {"strategy": strategy, "r_over_h": k, "insertion_speed_mm_s": speed,
                           "motion_step_mm": 1.0, "screw": "manual",
                           "screw_increment": "programmed"},
            "run": {"seed": seed, "depth_mm": 30.0},
        },
        "status": "inserted", "valid": True, "warnings": [], "invalid_reasons": [],
        "insertion_speed_mm_s": speed, "mean_fz_window_n": -10.0 + k,
        "mean_abs_fx_window_n": 0.1, "mean_abs_fy_window_n": 0.1,
    }  # fmt: skip
    return RunRecord(Path("runs") / name, RunSummary.from_json_dict(summary))


def test_strategy_speed_seed_and_name_are_not_a_different_setting():
    runs = [_record("a", "linear", 0.0), _record("b", "screw", 2.0, seed=3, speed=2.0)]
    assert setting_differences([r.summary for r in runs]) == {}


def test_runs_of_different_cells_are_refused_naming_the_key_and_nothing_is_written(tmp_path):
    runs = [
        _record("clearance_linear", "linear", 0.0, friction=0.15),
        _record("r_over_h=2_rep0", "screw", 2.0, friction=0.18, diameter=30.04),
    ]
    with pytest.raises(ConfigError) as err:
        write_comparison(runs, tmp_path / "cmp")
    message = str(err.value)
    assert message.startswith("compare: the runs are of different cells or settings")
    assert "cell.friction 0.15 (clearance_linear) vs 0.18 (r_over_h=2_rep0)" in message
    assert "cell.hole_diameter_mm 30.0" in message
    assert not (tmp_path / "cmp").exists()


def test_a_sweeps_grouped_axis_may_differ_but_not_within_a_group(tmp_path):
    runs = [_record(f"{s}_{f}", s, k, friction=f) for f in (0.1, 0.2)
            for s, k in (("linear", 0.0), ("screw", 1.0))]  # fmt: skip
    comparison = write_comparison(runs, tmp_path / "ok", group_by=["cell.friction"])
    assert [r["cell.friction"] for r in comparison.rows] == [0.1, 0.1, 0.2, 0.2]
    with pytest.raises(ConfigError, match="cell.friction"):
        write_comparison(runs, tmp_path / "pooled")


def test_compare_refuses_a_clearance_run_against_another_cells_run(tmp_path):
    """The trial's `compare runs/clearance_linear runs/table5_sweep/runs/r_over_h=2_rep0`: the
    second cell's friction differs; it printed R'_Fz 38.3 %, exit 0."""
    from conftest import SCENARIOS, run_cli

    short = ["--set", "run.depth_mm=2", "--set", "run.window_mm=[0,2]"]
    for name, extra in (("lin", []), ("scr", ["--set", "controller.strategy=screw",
                                              "--set", "cell.friction=0.18"])):  # fmt: skip
        done = run_cli("run", str(SCENARIOS / "table5.yaml"), "--out", name, *short, *extra,
                       cwd=tmp_path)  # fmt: skip
        assert done.returncode == 0, done.stderr
    result = run_cli("compare", "lin", "scr", "--out", "cmp", cwd=tmp_path)
    assert result.returncode == 2
    (line,) = result.stderr.strip().splitlines()
    assert "cell.friction 0.15 (lin) vs 0.18 (scr)" in line, line
    assert "R'_Fz" not in result.stdout and not (tmp_path / "cmp").exists()  # nothing written
