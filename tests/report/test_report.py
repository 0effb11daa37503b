"""`screwbench report --quick`: the three families reproduce the paper's tables (slow)."""

from __future__ import annotations

import json
import time

import numpy as np
import pytest

from conftest import SCENARIOS
from screwbench import load_scenario, paper, theory
from screwbench.report import build_report
from screwbench.studies.unknowns import UNKNOWNS

pytestmark = pytest.mark.slow


def test_quick_report_meets_the_papers_tables(tmp_path):
    start = time.perf_counter()
    page = build_report(tmp_path, quick=True, workers=2)
    elapsed = time.perf_counter() - start
    head = json.loads((tmp_path / "report.json").read_text())
    card = {t["table"]: t for t in head["scorecard"]}
    assert len(card) == 6  # Tables 1, 2 (three settings), 4, 5
    # Table 4: R_h, f_a and M_t at the steady stroke ends (scored: converged in the time
    # step), and at the reversal peaks (the paper's reading) beside, not scored.
    table4 = [t for t in head["scorecard"] if t["table"] == "Table 4"]
    assert [(t["unit"], t["scored"]) for t in table4] == [
        ("pp", True),
        ("N", True),
        ("N m", True),
        ("pp", False),
        ("N", False),
        ("N m", False),
    ]
    # The two calibrations hold: Table 1's median k'/k, Table 5's linear F_z.
    t1 = [r["sim"] for r in card["Table 1"]["rows"]]
    paper_median = np.median([100 * k_paper / k for k, (_, _, k_paper) in paper.TABLE1.items()])
    assert np.median(t1) == pytest.approx(paper_median, abs=1.5)
    linear = card["Table 5"]["rows"][0]
    assert linear["band"][0] <= paper.TABLE5_LINEAR_FZ_N <= linear["band"][1]
    # Honest: Table 5's RMS is over its four measured ratio rows, recomputed here from the rows;
    # the calibrated row apart; the measurement's own resolution beside it (its R' column
    # against the ratio of its own F_z means).
    t5 = card["Table 5"]
    ratio_rows = [r for r in t5["rows"] if r["label"].startswith("r/h")]
    assert t5["rms_rows"] == [r["label"] for r in ratio_rows]
    rms = np.sqrt(np.mean([(r["sim"] - r["measured"]) ** 2 for r in ratio_rows]))
    assert t5["rms_sim_pp"] == pytest.approx(rms)
    # by hand from the paper: 86.15 - 83.6, 73.47 - 73.7, 59.62 - 61.7, 51.71 - 50.4 (pp)
    assert t5["resolution_pp"] == pytest.approx(1.775, abs=0.005)
    assert "calibrated" in t5["calibrated_rows"]
    # Bands from 3 repeats in --quick for Tables 1, 2 and 4 as well.
    for t in [card["Table 1"], *table4]:
        assert all(r["repeats"] >= 3 and r["band"] is not None for r in t["rows"]), t["quantity"]
    # Predictions at Fig. 19's speeds for every r/h, and a sensitivity entry per swept unknown.
    assert {(p["v_a mm/s"], p["r/h"]) for p in head["predictions"]} == {
        (v, f"{k:g}") for v in (0.5, 1.0, 2.0) for k in paper.TABLE5
    }
    swept = [u.quantity for u in UNKNOWNS if u.swept]
    assert sorted(e["unknown"] for e in head["sensitivity"]) == sorted(swept)
    # The hole tilt moves the linear F_z most (a 0.1 deg tilt barely meets the wall).
    tilt = next(e for e in head["sensitivity"] if e["unknown"].startswith("hole tilt"))
    assert abs(tilt["linear_fz_n"]["high"]) > 2 * abs(tilt["linear_fz_n"]["low"])
    # Predicted: k'/k below 100 % where the paper's is, in Table 1 and Table 2's settings.
    for name, t in card.items():
        if name.startswith("Table 1") or name.startswith("Table 2"):
            for r in t["rows"]:
                if r["measured"] < 100:
                    assert r["sim"] < 100, (name, r)
    # Table 5 at 1 mm/s and the speed study within 3 pp of Eq. 9; at 1 mm/s the simulation sits
    # on Eq. 9 with the circumferential mu lowered by the anisotropy a (the orthotropic law,
    # 1 / sqrt(1 + (a k)^2): docs/experiments.md), within 1 pp.
    assert all(abs(d) <= 3 for d in head["table5_diff_pp"])
    a = load_scenario(SCENARIOS / "table5.yaml").cell.friction_anisotropy
    for k, row in zip(paper.TABLE5, card["Table 5"]["rows"][1:], strict=True):
        assert row["sim"] == pytest.approx(100 * theory.axial_force_ratio(a * k), abs=1.0), k
    for diffs in head["speeds_diff_pp"].values():
        assert all(abs(d) <= 3 for d in diffs)
    # The straight elastic peg follows Eq. 35-36 at every row; the taper keeps Table 4's order.
    assert all(r >= 95 for r in head["straight_rh_pct"])
    assert np.all(np.diff(head["taper_fa_n"]) < 0)
    fa_linear = paper.TABLE4[0.0][1]
    assert fa_linear / 3 < head["taper_fa_n"][0] < 3 * fa_linear
    # The ablation names every cause and the full model's row comes first.
    assert [a["cause switched off"].split(" ")[0] for a in head["ablation"]] == [
        "none",
        "twist",
        "friction",
        "axis",
        "normal-force",
    ]
    # Self-contained HTML (figures embedded) and the Markdown twin.
    text = page.read_text()
    assert text.count("data:image/png;base64,") == 6 and "Scorecard" in text  # + the tornado
    assert "| k = r/h |" in (tmp_path / "report.md").read_text()
    assert "Generated by `screwbench report --quick`" in text  # what made the page
    # Reused on a second call: nothing is re-run.
    again = time.perf_counter()
    build_report(tmp_path, quick=True, workers=2)
    assert time.perf_counter() - again < 0.25 * elapsed
