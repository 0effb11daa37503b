"""`screwbench report --quick`: the three families reproduce the paper's tables (slow)."""

from __future__ import annotations

import json
import time

import numpy as np
import pytest

from conftest import SCENARIOS
from screwbench import load_scenario, theory
from screwbench.studies.report import build_report

pytestmark = pytest.mark.slow


def test_quick_report_meets_the_papers_tables(tmp_path):
    start = time.perf_counter()
    page = build_report(tmp_path, quick=True, workers=2)
    elapsed = time.perf_counter() - start
    head = json.loads((tmp_path / "report.json").read_text())
    card = {t["table"]: t for t in head["scorecard"]}
    assert len(card) == 6  # Tables 1, 2 (three settings), 4, 5
    # The two calibrations hold: Table 1's median k'/k, Table 5's linear F_z.
    t1 = [r["sim"] for r in card["Table 1"]["rows"]]
    assert np.median(t1) == pytest.approx(93.4, abs=1.5)
    linear = card["Table 5"]["rows"][0]
    assert linear["band"][0] <= -11.12 <= linear["band"][1]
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
    for k, row in zip((0.6, 1.0, 1.5, 2.0), card["Table 5"]["rows"][1:], strict=True):
        assert row["sim"] == pytest.approx(100 * theory.axial_force_ratio(a * k), abs=1.0), k
    for diffs in head["speeds_diff_pp"].values():
        assert all(abs(d) <= 3 for d in diffs)
    # The straight elastic peg follows Eq. 35-36 up to r/h 2; the taper keeps Table 4's order.
    assert all(r >= 95 for r in head["straight_rh_pct"][:-1])
    assert np.all(np.diff(head["taper_fa_n"]) < 0)
    assert 58.73 / 3 < head["taper_fa_n"][0] < 3 * 58.73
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
    assert text.count("data:image/png;base64,") == 5 and "Scorecard" in text
    assert "| k = r/h |" in (tmp_path / "report.md").read_text()
    # Reused on a second call: nothing is re-run.
    again = time.perf_counter()
    build_report(tmp_path, quick=True, workers=2)
    assert time.perf_counter() - again < 0.25 * elapsed
