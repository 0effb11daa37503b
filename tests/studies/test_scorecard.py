"""The scorecard's declared calibrations are the values the shipped scenarios run with."""

import pytest

from conftest import SCENARIOS
from screwbench import load_scenario
from screwbench.sim.summary import RunSummary
from screwbench.studies.unknowns import CALIBRATED, UNKNOWNS


def test_at_most_two_scalars_are_calibrated_and_they_are_the_shipped_values():
    calibrated = [u for u in UNKNOWNS if u.kind == "calibrated"]
    assert len(calibrated) == len(CALIBRATED) <= 2
    s = load_scenario(SCENARIOS / "table5.yaml")
    step = f"{s.to_dict()['controller']['admittance_step_mm']:g} mm"
    anisotropy = f"{s.cell.friction_anisotropy:g}"
    assert step in CALIBRATED[("table5", "linear F_z")]
    assert anisotropy in CALIBRATED[("table1", "median k'/k")]
    assert any(step in u.value for u in calibrated)
    assert any(anisotropy == u.value for u in calibrated)


def _table4_summaries(values_pct):
    """Taper-peg summaries at r/h 1 whose h'_W / h_W are `values_pct`."""
    scenario = load_scenario(
        SCENARIOS / "interference_taper.yaml",
        ["controller.strategy=screw", "controller.r_over_h=1"],
    ).to_dict()
    return [{"scenario": scenario, "h_w_mm": v / 100, "h_w_theory_mm": 1.0} for v in values_pct]


def _summaries(*trees):
    """The run summaries of these summary.json contents (an interference fit's readings are its
    `extra`)."""
    return [RunSummary.from_json_dict({"status": "inserted", **tree}) for tree in trees]


def test_one_repeat_has_no_band_and_says_so():
    from screwbench.report.tables import score_rows, score_summary_rows
    from screwbench.studies.scorecard import table4_score

    one = table4_score(_summaries(*_table4_summaries([80.0])))
    row = next(r for r in one.rows if r.label == "r/h 1")
    assert row.sim == 80.0 and row.band is None and row.inside is None
    assert one.inside_text == "one repeat: no band"
    assert score_summary_rows([one])[0][5] == "one repeat: no band"
    assert [r[4] for r in score_rows(one) if r[0] == "r/h 1"] == ["one repeat: no band"]
    three = table4_score(_summaries(*_table4_summaries([80.0, 90.0, 100.0])))
    row = next(r for r in three.rows if r.label == "r/h 1")
    assert row.band == (90.0 - 1.96 * 10.0, 90.0 + 1.96 * 10.0)  # mean +- 1.96 sd (sd = 10)
    assert three.inside_text.endswith("of 1")


def test_table5_rms_counts_the_four_ratio_rows_and_keeps_the_calibrated_row_apart():
    """A Table 5 score whose ratio rows sit exactly on the paper: RMS 0 over the four ratio
    rows, whatever the calibrated linear F_z row says; the paper's own resolution beside."""
    from screwbench import paper
    from screwbench.studies.scorecard import ScoreRow, TableScore

    rows = [ScoreRow(label="linear F_z (N)", measured=-11.12, theory=None, sim=-15.0,
                     band=None, repeats=10, note="calibrated")]  # fmt: skip
    rows += [
        ScoreRow(label=f"r/h {k:g}", measured=m, theory=m + 1.0, sim=m, band=(m - 1, m + 1),
                 repeats=10)
        for k, m in paper.TABLE5.items()
    ]  # fmt: skip
    score = TableScore(table="Table 5", quantity="R'", rows=rows, resolution_pp=1.77)
    assert score.rms_sim == 0.0 and score.rms_theory == 1.0
    assert score.inside == (4, 4)
    assert score.calibrated_text == "linear F_z (N): sim -15 against -11.12 measured (calibrated)"
    # The paper's R' column against its own F_z means (Table 5): 86.2/73.5/59.6/51.7 listed as
    # 83.6/73.7/61.7/50.4.
    assert abs(paper.table5_resolution_pp() - 1.774) < 1e-3


def test_table4_scores_the_papers_reading_and_its_wrench_against_eq_9_on_its_linear_f_a():
    """Table 4 at the peaks (the paper's reading): R_h from `h_w_peaks_mm`, and f_a, M_t rows
    whose theory is Eq. 9-10 on the paper's linear f_a (58.73 N): at r/h 1, f_a 58.73 / sqrt 2
    and M_t 15 mm x 58.73 / sqrt 2; the linear row scores f_a only; the RMS in N."""
    import math

    from screwbench import paper
    from screwbench.studies.scorecard import table4_score, table4_wrench_scores

    screw = _table4_summaries([80.0])[0]
    screw.update(h_w_peaks_mm=0.9, fa_peak_n=30.0, mt_peak_nm=0.5)
    linear_scenario = load_scenario(
        SCENARIOS / "interference_taper.yaml", ["controller.strategy=linear"]
    ).to_dict()
    linear = {"scenario": linear_scenario, "fa_peak_n": 60.0, "mt_peak_nm": 0.0}
    peaks = table4_score(_summaries(screw, linear), "peaks")
    assert next(r for r in peaks.rows if r.label == "r/h 1").sim == 90.0
    assert "paper's reading" in peaks.quantity
    fa, mt = table4_wrench_scores(_summaries(screw, linear), "peaks")
    assert fa.unit == "N" and mt.unit == "N m"
    row = next(r for r in fa.rows if r.label == "r/h 1")
    assert row.theory == pytest.approx(58.73 / math.sqrt(2), rel=1e-12)
    assert row.sim == 30.0 and row.measured == 34.45
    assert next(r for r in fa.rows if r.label == "linear").sim == 60.0
    assert "linear" not in [r.label for r in mt.rows]
    row = next(r for r in mt.rows if r.label == "r/h 1")
    assert row.theory == pytest.approx(0.015 * 58.73 / math.sqrt(2), rel=1e-12) and row.sim == 0.5
    # two measured rows have a simulated value: linear (60 - 58.73) and r/h 1 (30 - 34.45)
    assert fa.rms_sim == pytest.approx(math.sqrt(((60 - 58.73) ** 2 + (30 - 34.45) ** 2) / 2))
    assert paper.TABLE4[1.0][1] == 34.45


def test_table4_scores_the_steady_stroke_ends_and_shows_the_peaks_beside():
    """Table 4's score is the converged reading, the strokes' steady ends (R_h from `h_w_mm`,
    f_a from `fa_n`, M_t from `mt_nm`); the reversal peaks, which move with the time step, are
    scored False and labelled as beside, not scored."""
    from screwbench.studies.scorecard import table4_score, table4_wrench_scores

    screw = _table4_summaries([80.0])[0]
    screw.update(h_w_peaks_mm=0.9, fa_n=20.0, mt_nm=0.25, fa_peak_n=30.0, mt_peak_nm=0.5)
    linear_scenario = load_scenario(
        SCENARIOS / "interference_taper.yaml", ["controller.strategy=linear"]
    ).to_dict()
    linear = {"scenario": linear_scenario, "fa_n": 55.0, "fa_peak_n": 60.0, "mt_peak_nm": 0.0}
    scored = [
        table4_score(_summaries(screw, linear)),
        *table4_wrench_scores(_summaries(screw, linear)),
    ]
    beside = [table4_score(_summaries(screw, linear), "peaks"),
              *table4_wrench_scores(_summaries(screw, linear), "peaks")]  # fmt: skip
    assert all(t.scored and t.to_dict()["scored"] for t in scored)
    assert not any(t.scored or t.to_dict()["scored"] for t in beside)
    rh, fa, mt = ({r.label: r.sim for r in t.rows} for t in scored)
    assert (rh["r/h 1"], fa["r/h 1"], fa["linear"], mt["r/h 1"]) == (80.0, 20.0, 55.0, 0.25)
    rh, fa, mt = ({r.label: r.sim for r in t.rows} for t in beside)
    assert (rh["r/h 1"], fa["r/h 1"], fa["linear"], mt["r/h 1"]) == (90.0, 30.0, 60.0, 0.5)
    for t in beside:
        assert "reversal peaks" in t.quantity and "not scored" in t.quantity
    assert len({t.quantity for t in [*scored, *beside]}) == 6  # each told apart by its name


def test_the_report_scores_table4_steady_first_and_the_peaks_beside():
    """The report's scorecard (`report.tables.scores`): of Table 4's six entries, the scored
    three read the steady ends and come first; the three at the peaks follow, not scored."""
    from screwbench.report import tables

    screw = _table4_summaries([80.0])[0]
    screw.update(h_w_peaks_mm=0.9, fa_n=20.0, mt_nm=0.25, fa_peak_n=30.0, mt_peak_nm=0.5)
    t4 = [
        t
        for t in tables.scores(_empty_results({"r": _summaries(screw)[0]}))
        if t.table == "Table 4"
    ]
    assert [t.scored for t in t4] == [True] * 3 + [False] * 3
    assert next(r for r in t4[0].rows if r.label == "r/h 1").sim == 80.0
    assert next(r for r in t4[3].rows if r.label == "r/h 1").sim == 90.0


def _empty_results(taper):
    """A report's results with the taper family `taper` and every other family empty."""
    from screwbench.report.families import PAPER_TABLE2

    return {"table1": {}, "table2": {s: {} for s in PAPER_TABLE2}, "taper": taper,
            "table5": {}}  # fmt: skip


def test_the_table4_figure_is_drawn_from_summaries(tmp_path):
    """report.html's Table 4 figure: R_h at the peaks and steady against the paper's and the
    wedge's estimate, the wind-up beside the stroke, from the taper family's summaries."""
    from screwbench.report.figures import fig_table4

    summaries = []
    for k in (0.3, 1.0, 4.0):
        scenario = load_scenario(
            SCENARIOS / "interference_taper.yaml", [f"controller.r_over_h={k}"]
        ).to_dict()
        readings = {"h_w_theory_mm": 15 * k, "h_w_mm": 13 * k, "h_w_peaks_mm": 12 * k}
        summaries.append({"scenario": scenario, **readings, "stroke_deg": 3.4 * k,
                          "windup_deg": 0.03})  # fmt: skip
    path = tmp_path / "table4.png"
    fig_table4(_summaries(*summaries), path)
    assert path.read_bytes()[:8] == b"\x89PNG\r\n\x1a\n" and path.stat().st_size > 20_000


def test_a_table_with_several_scores_names_each_by_its_quantity():
    """report.html's per-row tables: Table 4's four scores are told apart by their quantity."""
    from screwbench.report.render import _score_name
    from screwbench.studies.scorecard import TableScore

    scores = [TableScore(table="Table 1", quantity="k'/k", rows=[]),
              TableScore(table="Table 4", quantity="R_h", rows=[]),
              TableScore(table="Table 4", quantity="f_a (N)", rows=[], unit="N")]  # fmt: skip
    assert [_score_name(t, scores) for t in scores] == [
        "Table 1",
        "Table 4, R_h",
        "Table 4, f_a (N)",
    ]
