"""End-to-end runs: the friction-ratio regression, determinism, a jam, the guards."""

from __future__ import annotations

import math

import numpy as np
import pytest

from conftest import SCENARIOS
from screwbench import run_scenario
from screwbench.control import ScrewTerm
from screwbench.outputs.timeseries import write_table
from screwbench.scenario import load_scenario
from screwbench.sim.result import COLUMN, DEPTH
from screwbench.sim.summary import RunSummary
from screwbench.theory import axial_force_ratio as theory_ratio


def _fz(overrides: list[str], must_insert: bool = True) -> RunSummary:
    result = run_scenario(load_scenario(SCENARIOS / "table5.yaml", overrides))
    if must_insert:
        assert result.status == "inserted", result.reason
    return result.summary


@pytest.fixture(scope="module")
def linear_summary():
    return _fz([])


def _ratio(linear: RunSummary, overrides: list[str]) -> float:
    screw = _fz(["controller.strategy=screw", *overrides])
    return screw.mean_fz_window_n / linear.mean_fz_window_n


@pytest.mark.xdist_group("linear_summary")  # one worker: the linear run once
def test_friction_ratio_regression(linear_summary):
    """CI regression: R'_Fz of the Table 5 setup at r/h = 1 within 3 pp of Eq. 9."""
    assert -20.0 <= linear_summary.mean_fz_window_n <= -5.0
    ratio = _ratio(linear_summary, ["controller.r_over_h=1"])
    assert abs(ratio - theory_ratio(1.0)) <= 0.03


# Slow: the pyramidal cone's runs take twice an elliptic cone's. That the CI check catches a
# changed physics stays in the default run (tests/regression/test_check.py: a broken Eq. 42
# alternation, a +10 % friction).
@pytest.mark.slow
def test_regression_catches_a_pyramidal_cone():
    # With a pyramidal cone the regression must fail: a run that does not insert, or a ratio
    # off Eq. 9 by more than the 3 pp tolerance.
    linear = _fz(["cell.cone=pyramidal"], must_insert=False)
    screw = _fz(
        ["cell.cone=pyramidal", "controller.strategy=screw", "controller.r_over_h=1"],
        must_insert=False,
    )
    inserted = linear.status == screw.status == "inserted"
    assert (
        not inserted
        or abs(screw.mean_fz_window_n / linear.mean_fz_window_n - theory_ratio(1.0)) > 0.03
    )


@pytest.mark.xdist_group("linear_summary")  # one worker: the linear run once
def test_regression_catches_broken_alternation(linear_summary, monkeypatch):
    # A reciprocation that flips every control period instead of every motion step.
    original = ScrewTerm.rotation

    def flip_every_call(self, dz_m):
        self.progress_m = self.motion_step_m  # force a step boundary at each call
        return original(self, dz_m)

    monkeypatch.setattr(ScrewTerm, "rotation", flip_every_call)
    ratio = _ratio(linear_summary, ["controller.r_over_h=1"])
    assert abs(ratio - theory_ratio(1.0)) > 0.03


def test_same_scenario_and_seed_give_identical_timeseries(tmp_path):
    overrides = [
        "run.depth_mm=2",
        "run.window_mm=[0,2]",
        "sensor.force_noise_n=0.05",
        "controller.strategy=screw",
    ]
    tables = []
    for i in range(2):
        result = run_scenario(load_scenario(SCENARIOS / "table5.yaml", overrides))
        write_table(result.table, tmp_path / f"t{i}.csv")
        tables.append((tmp_path / f"t{i}.csv").read_bytes())
    assert tables[0] == tables[1]


def test_a_tilted_hole_jams_linear_insertion():
    result = run_scenario(load_scenario(SCENARIOS / "jam_linear.yaml"))
    assert result.status == "jammed"
    assert 0 < result.summary.depth_reached_mm < 30
    assert "depth" in result.reason or "mm" in result.reason


@pytest.mark.xdist_group("linear_summary")  # one worker: the linear run once
def test_summary_has_the_contract_keys(linear_summary):
    for key in (
        "status",
        "reason",
        "depth_reached_mm",
        "mean_fz_window_n",
        "mean_abs_fx_window_n",
        "mean_abs_fy_window_n",
        "max_abs_force_n",
        "max_abs_mz_nm",
        "max_penetration_mm",
        "insertion_speed_mm_s",
        "sim_time_s",
        "wall_time_s",
        "realtime_factor",
        "scenario",
    ):
        assert key in linear_summary.to_json_dict()
    assert linear_summary.insertion_speed_mm_s == pytest.approx(1.0, rel=0.01)
    assert linear_summary.max_penetration_mm < 0.1 * 0.02  # < 10 % of radial clearance
    assert math.isfinite(linear_summary.realtime_factor)


def test_protective_stop_aborts_the_run():
    # A 1 N force range: the first contact trips it.
    result = run_scenario(
        load_scenario(
            SCENARIOS / "table5.yaml",
            ["sensor.force_range_n=1", "run.depth_mm=20", "run.window_mm=[10,18]"],
        )
    )
    assert result.status == "aborted" and "protective stop" in result.reason
    assert np.all(np.isfinite(result.table))


@pytest.mark.parametrize("increment", ["actual", "programmed"])
def test_eq42_increment_decides_whether_a_stalled_peg_keeps_turning(increment):
    """Wedged at 2 deg of tilt: Eq. 42 on the actual dz stops turning with the insertion; on the
    programmed v_a T it keeps reciprocating and winds the wrist against the wedge, until the
    stiff chain's M_z reaches the sensor's 15 N m range (a protective stop)."""
    overrides = [
        "controller.strategy=screw",
        "controller.r_over_h=1",
        f"controller.screw_increment={increment}",
    ]
    result = run_scenario(load_scenario(SCENARIOS / "jam_linear.yaml", overrides))
    if increment == "actual":
        assert result.status == "jammed"
    else:
        assert result.status == "jammed" or (
            result.status == "aborted"
            and "protective stop" in result.reason
            and abs(result.table[-1, COLUMN["mz_nm"]]) >= 0.9 * 15.0
        ), result.reason
    last = result.table[-80:]  # the last ~1 s of the stall
    turned_deg = math.degrees(np.abs(np.diff(last[:, COLUMN["q6_rad"]])).sum())
    h_deg_per_mm = math.degrees(1e-3 / (0.5 * 29.96e-3))  # 1/h for r/h = 1
    if increment == "actual":
        depth_mm = last[-1, DEPTH] - last[0, DEPTH]
        assert turned_deg < 2 * h_deg_per_mm * max(depth_mm, 0.0) + 0.02
    else:  # v_a T / h per period: ~3.8 deg/s at 1 mm/s, whatever the depth does
        assert turned_deg > 0.3 * h_deg_per_mm * 1.0
