"""The main result's figure (`experiments.clearance.ratio_figure`): what it plots is the
comparison's ratios, Eq. 9 computed here by hand, the paper's Table 5 where the rows have it; and
the overlay's zoom to contact (`outputs.plots.contact_onset_mm`)."""

from __future__ import annotations

import math

import numpy as np
import pytest

from screwbench.experiments.clearance import Clearance, ratio_figure
from screwbench.outputs.plots import contact_onset_mm, plot_ratio_vs_r_over_h
from screwbench.sim.result import COLUMNS, DEPTH, FZ
from screwbench.sim.summary import RunSummary

LINEAR_FZ = {0: -10.0, 1: -11.0, 2: -12.0}  # per seed
SCREW_FZ = {1.0: {0: -7.0, 1: -8.0, 2: -8.5}, 2.0: {0: -5.0, 1: -5.5, 2: -6.5}}


def _summary(strategy, k, seed, fz, speed=1.0, friction=0.15, peg_mm=29.96):
    return RunSummary.from_json_dict({
        "scenario": {
            "cell": {"friction": friction, "peg_diameter_mm": peg_mm, "hole_diameter_mm": 30.0},
            "controller": {"strategy": strategy, "r_over_h": k, "insertion_speed_mm_s": speed,
                           "motion_step_mm": 1.0, "screw_increment": "programmed"},
            "run": {"seed": seed},
        },
        "insertion_speed_mm_s": speed, "status": "inserted", "valid": True, "warnings": [],
        "invalid_reasons": [], "mean_fz_window_n": fz, "mean_abs_fx_window_n": 0.1,
        "mean_abs_fy_window_n": 0.1,
    })  # fmt: skip


def _runs(speed=1.0, friction=0.15, peg_mm=29.96):
    runs = [_summary("linear", 0.0, s, f, speed, friction, peg_mm) for s, f in LINEAR_FZ.items()]
    for k, by_seed in SCREW_FZ.items():
        runs += [_summary("screw", k, s, f, speed, friction, peg_mm) for s, f in by_seed.items()]
    return runs


def test_the_figure_plots_the_paired_ratios_eq9_and_the_papers_points():
    figure = ratio_figure(Clearance().setting_groups(_runs()))
    (series,) = figure.series
    assert series.r_over_h == (0.0, 1.0, 2.0)
    linear = np.mean(list(LINEAR_FZ.values()))
    for k, pct, band in zip(series.r_over_h[1:], series.ratio_pct[1:], series.band_pct[1:],
                            strict=True):  # fmt: skip
        assert pct == pytest.approx(100 * np.mean(list(SCREW_FZ[k].values())) / linear)
        paired = [100 * SCREW_FZ[k][s] / LINEAR_FZ[s] for s in LINEAR_FZ]
        sd = np.std(paired, ddof=1)
        assert band == pytest.approx((pct - sd, pct + sd))
    assert series.ratio_pct[0] == 100.0 and series.band_pct[0] is None  # the reference
    assert series.runs == (3, 3, 3)
    ks, theory = figure.theory
    assert ks[0] == 0 and ks[-1] == 2.0
    assert theory == pytest.approx([100 / math.sqrt(1 + k * k) for k in ks])
    assert figure.paper == ((1.0, 73.7), (2.0, 50.4))  # Table 5 at the rows' r/h


def test_the_papers_points_only_where_the_paper_measured_and_settings_apart(tmp_path):
    runs = _runs(speed=2.0, friction=0.15) + _runs(speed=2.0, friction=0.2)
    figure = ratio_figure(Clearance().setting_groups(runs))
    assert figure.paper == ()  # the paper measured at 1 mm/s
    assert ratio_figure(Clearance().setting_groups(_runs(peg_mm=29.9))).paper == ()  # its part
    assert sorted(s.label for s in figure.series) == [
        "screw, v_a 2 mm/s, cell.friction 0.15",
        "screw, v_a 2 mm/s, cell.friction 0.2",
    ]
    plot_ratio_vs_r_over_h(figure, tmp_path / "f.png")
    assert (tmp_path / "f.png").stat().st_size > 10_000


def test_the_overlay_starts_at_contact_not_at_a_chamfer_spike():
    depth = np.linspace(-1.0, 30.0, 31001)
    table = np.zeros((len(depth), len(COLUMNS)))
    table[:, DEPTH] = depth
    table[np.abs(depth - 0.7) < 0.003, FZ] = -1.5  # the chamfer crossing's momentary spike
    table[depth >= 13.2, FZ] = -5.0  # the peg meets the bore's wall
    assert contact_onset_mm(table) == pytest.approx(13.2, abs=0.01)
    table[:, FZ] = 0.0  # never in contact: the run's last depth
    assert contact_onset_mm(table) == pytest.approx(30.0)


def test_the_report_draws_it_over_table5_and_the_speed_study(tmp_path):
    from screwbench.report.figures import fig_ratio

    named = lambda runs: {f"run{i}": s for i, s in enumerate(runs)}  # noqa: E731
    results = {"table5": named(_runs(speed=1.0)), "speeds": named(_runs(speed=2.0))}
    fig_ratio(results, tmp_path / "ratio.png")
    assert (tmp_path / "ratio.png").stat().st_size > 10_000
    groups = Clearance().setting_groups([*results["table5"].values(), *results["speeds"].values()])
    labels = [s.label for s in ratio_figure(groups).series]
    assert labels == ["screw, v_a 1 mm/s", "screw, v_a 2 mm/s"]  # one setting, two speeds
