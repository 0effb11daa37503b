"""The robustness benchmark (`studies.robustness`): its analysis, and the 200-draw study (slow;
docs/robustness.md)."""

from __future__ import annotations

import json
import math

import pytest

from conftest import SCENARIOS
from screwbench import load_scenario, theory
from screwbench.studies.random_sweep import run_sweep_file
from screwbench.studies.robustness import analyse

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
        _row("screw_2", 1, -4.0, pen_mm=3e-3),
    ]
    report = analyse(rows)
    r = report.ratio["screw_1"]
    assert r["draws"] == 2
    assert r["deviation_pp"] == pytest.approx([70 - k1, 75 - k1])
    # R'+ 80 % against R'- 60 % on draw 0, equal on draw 1
    assert r["stroke_asymmetry_pp"]["mean"] == pytest.approx(0.5 * (20.0 + 0.0))
    assert report.numerical_aborts == 1 and report.over_limit_anywhere == 1
    assert report.no_contact_fraction["linear"] == pytest.approx(1 / 3)
    assert report.statuses["screw_2"] == {"aborted": 1, "inserted": 1}


@pytest.mark.slow
@pytest.mark.xfail(
    strict=True,
    reason="at dt 0.5 ms 87 of the 600 runs pass through a wall (tight clearance, high mu, fast "
    "v_a), 3 of them in the window, and too few screw draws stay valid; dt 0.25 ms resolved 16 "
    "of 16 re-run (docs/robustness.md)",
)
def test_robustness_over_200_draws(tmp_path):
    result = run_sweep_file(SWEEP, tmp_path / "robustness", samples=200)
    report = analyse(result.rows)
    assert report.draws == 200 and report.runs == 600
    assert report.numerical_aborts == 0
    for r in result.rows:  # an abort is a protective stop (the driven screw's M_z), no other
        if r["status"] == "aborted":
            assert "protective stop" in r["reason"], r["name"]
    assert report.over_limit_window == 0 and report.max_penetration_window_um < 2.0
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
