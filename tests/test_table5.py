"""The paper's Table 5 and the Fig. 19 speed study, at full length (slow: pytest -m slow)."""

from __future__ import annotations

from pathlib import Path

import pytest

from screwbench.analysis import theory_ratio
from screwbench.scenario import load_scenario
from screwbench.simulation import run_scenario

SCENARIO = Path(__file__).resolve().parents[1] / "scenarios" / "table5.yaml"
R_OVER_H = [0.6, 1.0, 1.5, 2.0]

pytestmark = pytest.mark.slow


def _run(speed: float, k: float | None) -> dict:
    overrides = [f"controller.insertion_speed_mm_s={speed}"]
    if k is not None:
        overrides += ["controller.strategy=screw", f"controller.r_over_h={k}"]
    result = run_scenario(load_scenario(SCENARIO, overrides))
    return result.summary


@pytest.fixture(scope="module", params=[0.5, 1.0, 2.0], ids=lambda v: f"v_a={v}")
def study(request):
    speed = request.param
    return speed, _run(speed, None), {k: _run(speed, k) for k in R_OVER_H}


def test_every_run_inserts_without_warnings_or_deep_penetration(study):
    _, linear, screws = study
    for summary in [linear, *screws.values()]:
        assert summary["status"] == "inserted", summary["reason"]
        assert summary["depth_reached_mm"] >= 30.0
        assert summary["max_penetration_mm"] < 0.1 * 0.02  # 10 % of the radial clearance


def test_reduction_follows_eq9_at_every_speed(study):
    _, linear, screws = study
    for k, summary in screws.items():
        ratio = summary["mean_fz_window_n"] / linear["mean_fz_window_n"]
        assert abs(ratio - theory_ratio(k)) <= 0.03, (k, ratio)


def test_linear_force_is_of_the_papers_order_at_1_mm_s(study):
    speed, linear, _ = study
    if speed != 1.0:
        pytest.skip("the paper's -11.12 N is for v_a = 1 mm/s")
    assert -20.0 <= linear["mean_fz_window_n"] <= -5.0
    assert linear["insertion_speed_mm_s"] == pytest.approx(1.0, rel=0.01)


def test_lateral_forces_of_screw_runs_stay_near_linear(study):
    speed, linear, screws = study
    off = [
        (k, key, round(summary[key] / linear[key], 3))
        for k, summary in screws.items()
        for key in ("mean_abs_fx_window_n", "mean_abs_fy_window_n")
        if summary[key] != pytest.approx(linear[key], rel=0.2)
    ]
    if off and speed == 2.0:
        # Known and open (docs/controller.md, "Measured"): at 2 mm/s mean |F_x| of the screw
        # runs is 1.6-2.0x linear; |F_y| stays within 5 %. At 0.5 and 1 mm/s both are within 14 %.
        pytest.xfail(f"screw/linear lateral force ratios outside 20 %: {off}")
    assert not off, off


def test_ten_seeded_repeats_reproduce_table5(tmp_path):
    """Table 5 as the paper measured it: 10 repeats per r/h (seeded sensor noise and fixturing
    scatter), mean R_Fz within 3 pp of Eq. 9, the spread reported."""
    from screwbench.analysis import sweep

    rows = sweep(SCENARIO, {"controller.r_over_h": [0, *R_OVER_H]}, tmp_path, repeats=10, workers=2)
    assert all(r["runs"] == 10 and r["statuses"] == ["inserted"] for r in rows)
    for r in rows[1:]:
        assert abs(r["diff_pp"]) <= 3.0, r
        assert r["ratio_std_pct"] is not None and r["ratio_std_pct"] < 3.0
