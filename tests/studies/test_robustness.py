"""The robustness benchmark (`studies.robustness`): its analysis, and the 200-draw study (slow;
docs/robustness.md)."""

from __future__ import annotations

import json
import math

import pytest

from conftest import SCENARIOS
from screwbench import load_scenario, theory
from screwbench.studies.random_sweep import run_sweep_file
from screwbench.studies.robustness import (
    analyse,
    compare_with_reference,
    format_comparison,
    format_report,
)

SWEEP = SCENARIOS / "robustness.yaml"


TABLE5 = SCENARIOS / "table5.yaml"


def _row(variant, sample, fz, azimuth=10.0, pos=None, neg=None, status="inserted", **extra):
    summary = {
        "status": status,
        "reason": extra.pop("reason", ""),
        "valid": extra.pop("valid", True),
        "invalid_reasons": extra.pop("invalid_reasons", []),
        "mean_fz_window_n": fz,
        "mean_fz_window_turning_pos_n": pos,
        "mean_fz_window_turning_neg_n": neg,
        "max_penetration_mm": extra.pop("pen_mm", 1e-3),
        "max_penetration_window_mm": extra.pop("pen_window_mm", 1e-3),
        "hole_pose_error": {"hole_tilt_azimuth_deg": azimuth},
        "scenario": {"cell": {"hole_diameter_mm": 30.0, "peg_diameter_mm": 29.96}},
    }
    return {"variant": variant, "sample": sample, "summary": json.dumps(summary)}


def test_the_analysis_pairs_each_screw_run_with_its_own_linear_run():
    k1 = 100 / math.sqrt(2)
    rows = [
        _row("linear", 0, -10.0, azimuth=10),
        _row("screw_1", 0, -7.0, azimuth=10, pos=-8.0, neg=-6.0),  # 70 %: -0.71 pp
        _row("linear", 1, -20.0, azimuth=100),
        _row("screw_1", 1, -15.0, azimuth=100, pos=-15.0, neg=-15.0),  # 75 %: +4.29 pp
        _row("linear", 2, -10.0, azimuth=200, valid=False, invalid_reasons=["no contact ..."]),
        _row("screw_1", 2, -1.0, azimuth=200),  # its linear run is invalid: left out
        _row("screw_2", 0, -4.0, status="aborted", reason="MuJoCo warning: nan"),
        _row("screw_2", 1, -4.0, pen_mm=4e-3),
    ]
    report = analyse(rows)
    r = report.ratio["screw_1"]
    assert r["draws"] == 2
    assert r["deviation_pp"] == pytest.approx([70 - k1, 75 - k1])
    # R'+ 80 % against R'- 60 % on draw 0, equal on draw 1
    assert r["stroke_asymmetry_pp"]["mean"] == pytest.approx(0.5 * (20.0 + 0.0))
    assert report.numerical_aborts == 1 and report.over_limit_anywhere == 1
    assert report.over_limit_at_rest == 0  # (no error control said it was at rest)
    assert report.no_contact_fraction["linear"] == pytest.approx(1 / 3)
    assert report.statuses["screw_2"] == {"aborted": 1, "inserted": 1}


@pytest.mark.slow
def test_robustness_over_200_draws(tmp_path):
    # (about 7 min on 2 cores) An xfail until issue 36: 87 of the 600 runs passed through a
    # wall at the 0.5 ms step; with the step's error control, friction that sticks and stalls
    # decided at 62.5 us none does (docs/robustness.md).
    result = run_sweep_file(SWEEP, tmp_path / "robustness", samples=200)
    report = analyse(result.rows)
    assert report.draws == 200 and report.runs == 600
    assert report.numerical_aborts == 0
    for r in result.rows:  # an abort is a protective stop (the driven screw's M_z), no other
        if r["status"] == "aborted":
            assert "protective stop" in r["reason"], r["name"]
    assert report.over_limit_window == 0 and report.max_penetration_window_um < 3.5
    a = load_scenario(TABLE5).cell.friction_anisotropy
    for variant in ("screw_1", "screw_2"):
        ratio = report.ratio[variant]
        assert ratio["draws"] >= 140
        assert ratio["sd_of_azimuth_means_pp"] < 2.0
        # R' - Eq. 9 is the anisotropy's orthotropic shift (Eq. 9 at a k: +1.4 pp) plus the
        # bias of docs/robustness.md (+1.8 to +2.1 pp over these draws)
        k = ratio["r_over_h"]
        shift = 100 * (theory.axial_force_ratio(a * k) - theory.axial_force_ratio(k))
        assert abs(ratio["mean_pp"] - shift) < 2.5
        assert ratio["stroke_asymmetry_pp"]["mean_abs"] < 5.0
    assert max(report.no_contact_fraction.values()) < 0.1


def test_a_variant_with_one_usable_draw_prints_without_its_spreads():
    """One usable draw has no SD (None): the line says "-" where a spread would be."""
    text = format_report(analyse([_row("linear", 0, -10.0), _row("screw_1", 0, -7.0)]))
    line = next(line for line in text.splitlines() if line.startswith("  screw_1 (r/h"))
    assert "R' - Eq. 9 = " in line and "(SD - over 1 draws" in line


def test_a_sweep_against_its_reference_names_the_statuses_that_differ_and_the_ratio_moved():
    rows = [
        _row("linear", 0, -10.0),
        _row("screw_1", 0, -7.0),  # R' 70 %
        _row("linear", 1, -20.0, status="jammed"),
        _row("screw_1", 1, -15.0),
        _row("linear", 2, -10.0),
        _row("screw_1", 2, -8.0, valid=False),  # invalid: no ratio from draw 2
    ]
    reference = [
        _row("linear", 0, -10.0 * 1.05),
        _row("screw_1", 0, -7.5 * 1.05),  # R' 75 %
        _row("linear", 1, -20.0),
        _row("screw_1", 1, -14.0),
        _row("linear", 2, -12.0),
        _row("screw_1", 2, -8.0),
    ]
    c = compare_with_reference(rows, reference)
    assert (c.runs, c.draws, c.invalid) == (6, 3, 1)
    assert c.differ == [("linear", 1, "jammed", "inserted")]
    mine, theirs, pp, n = c.ratio_pp["screw_1"]
    assert (mine, theirs, n) == (pytest.approx(70.0), pytest.approx(75.0), 1)
    assert pp == pytest.approx(-5.0)
    # the linear F_z on draws 0 and 2 (draw 1 jammed): -10 / -10.5 - 1 and -10 / -12 - 1
    assert c.linear_errors == pytest.approx([1 / 1.05 - 1, 10 / 12 - 1])
    assert c.wall_ratio is None  # (these summaries record no wall time)
    text = format_comparison(c, "a uniform 0.125 ms reference")
    assert "3 draws: 1 default runs invalid, 1 statuses differ" in text
    assert "linear draw 1: jammed (reference inserted)" in text
    assert "-5.00 pp, mean over 1 draws" in text
