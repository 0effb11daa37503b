"""The report's tables: the point-contact rows (Tables 1-2), the interference rows (Table 4),
the clearance ratios (Table 5, the speed study), the scorecard's summary and rows, the ablation.
Each is a header and rows of values (`render` formats them)."""

from __future__ import annotations

from typing import Any

import numpy as np

from screwbench.control import REFERENCE, strategy_for
from screwbench.experiments.base import run_seed, run_speed, summary_value
from screwbench.experiments.clearance import Clearance
from screwbench.experiments.point_contact import point_contact_summary
from screwbench.report.families import (
    NORMAL_FORCE_ABLATION,
    PAPER_TABLE1,
    PAPER_TABLE2,
    PAPER_TABLE4,
    PAPER_TABLE5,
    SPEEDS,
    TABLE5_R_OVER_H,
    Family,
    Plan,
    ReportResults,
    first_run,
)
from screwbench.sim.summary import RunSummary
from screwbench.studies.scorecard import (
    ScoreRow,
    TableScore,
    point_contact_score,
    table4_score,
    table4_wrench_scores,
    table5_score,
)


def point_contact_rows(
    summaries: Family, paper: dict[float, tuple[float, float, float]]
) -> list[list[Any]]:
    rows = []
    for k, (p_mt, p_ma, p_k) in paper.items():
        s = point_contact_summary(summaries[first_run(k)])
        if s.k_measured is None or s.mu_a is None or s.mu_a_theory is None:
            raise ValueError(f"r/h {k:g}: the bench measured nothing ({s.reason})")
        rows.append(
            [
                k,
                s.k_theory,
                p_k,
                s.k_measured,
                100 * p_k / k,
                100 * s.k_measured / k,
                s.mu_a_theory,
                p_ma,
                s.mu_a,
                100 * (s.mu_a / s.mu_a_theory - 1),
                s.mu_t_theory,
                p_mt,
                s.mu_t,
            ]
        )
    return rows


POINT_HEADER = [
    "k = r/h",
    "k theory (Eq. 12)",
    "k' paper",
    "k' screwbench",
    "k'/k paper %",
    "k'/k screwbench %",
    "mu_a theory",
    "mu_a paper",
    "mu_a screwbench",
    "mu_a sim-theory %",
    "mu_t theory",
    "mu_t paper",
    "mu_t screwbench",
]


def table4_rows(results: ReportResults) -> list[list[Any]]:
    rows = []
    for k, (p_mt, p_fa, p_hw, p_h) in PAPER_TABLE4.items():
        t, s = results["taper"][first_run(k)], results["straight"][first_run(k)]
        rows.append(
            [
                REFERENCE if strategy_for(k) == REFERENCE else k,
                p_h,
                p_fa,
                p_mt,
                p_hw,
                100 * p_hw / p_h if p_h else None,
                summary_value(t, "fa_n"),
                summary_value(t, "mt_nm"),
                summary_value(t, "h_w_mm"),
                _rate_pct(t, "h_w_mm") if k else None,
                summary_value(s, "fa_theory_n"),
                summary_value(s, "fa_n"),
                summary_value(s, "mt_theory_nm"),
                summary_value(s, "mt_nm"),
                _rate_pct(s, "h_w_mm") if k else None,
                summary_value(t, "fa_peak_n"),
                summary_value(t, "mt_peak_nm"),
                _rate_pct(t, "h_w_peaks_mm") if k else None,
            ]
        )
    return rows


TABLE4_HEADER = [
    "r/h",
    "h_W theory mm (Eq. 39)",
    "f_a paper N",
    "M_t paper N m",
    "h'_W paper mm",
    "R_h paper %",
    "taper f_a N (steady stroke ends: scored)",
    "taper M_t N m (steady)",
    "taper h'_W mm (steady)",
    "taper R_h % (steady)",
    "straight f_a Eq. 35 N",
    "straight f_a N",
    "straight M_t Eq. 36 N m",
    "straight M_t N m",
    "straight R_h %",
    "taper f_a at the F_z reversal peak N (the paper's reading: beside, not scored)",
    "taper M_t at the M_z reversal peak N m (beside)",
    "taper R_h at the reversal peaks % (beside)",
]


def ratios(summaries: Family, speed: float) -> list[list[Any]]:
    """R'_Fz per r/h at one speed over the repeats: theory, paper, mean, std, difference, as the
    clearance experiment compares them (invalid runs never enter a ratio: `note` says why)."""
    rows = Clearance().comparison_rows(list(summaries.values()))
    by_key = {(r["strategy"], r["r_over_h"]): r for r in rows if r["insertion_speed_mm_s"] == speed}
    out = []
    for k in TABLE5_R_OVER_H:
        strategy = strategy_for(k)  # the grid's convention: r/h 0 is linear insertion
        r = by_key[strategy, k if strategy != REFERENCE else 0.0]
        out.append(
            [
                r["label"],
                r["theory_pct"],
                r["paper_pct"],
                r["ratio_pct"],
                r["ratio_std_pct"],
                r["diff_pp"],
                r["runs_used"],
                r["mean_fz_window_n"],
                r["note"] or None,
            ]
        )
    return out


TABLE5_HEADER = [
    "r/h",
    "R'_Fz theory % (Eq. 9)",
    "R'_Fz paper %",
    "R'_Fz screwbench %",
    "std %",
    "sim-theory pp",
    "runs",
    "mean F_z N",
    "note",
]


def scores(results: ReportResults) -> list[TableScore]:
    """The scorecard of Tables 1, 2, 4, 5 (`studies.scorecard`)."""
    out = [point_contact_score("Table 1", results["table1"].values(), PAPER_TABLE1)]
    for setting, (_, rows) in PAPER_TABLE2.items():
        out.append(
            point_contact_score(f"Table 2, {setting}", results["table2"][setting].values(), rows)
        )
    taper = list(results["taper"].values())
    out.append(table4_score(taper))  # the steady stroke ends: scored
    out.extend(table4_wrench_scores(taper))
    out.append(table4_score(taper, "peaks"))  # the paper's reading, beside (labelled)
    out.extend(table4_wrench_scores(taper, "peaks"))
    out.append(table5_score(results["table5"].values()))
    return out


SCORE_SUMMARY_HEADER = [
    "table",
    "quantity",
    "RMS sim - measured (in the quantity's unit, pp for a %; over its measured rows)",
    "RMS theory - measured",
    "the measurement's own resolution (pp)",
    "measured inside the sim's 95 % band",
    "calibrated (apart, in its unit)",
]
SCORE_HEADER = ["row", "measured", "theory", "sim mean", "sim 95 % band", "inside", "repeats"]


PAPER_TABLE5_SPEED = 1.0  # mm/s: Table 5's v_a
PREDICTION_HEADER = [
    "v_a mm/s",
    "r/h",
    "R'_Fz predicted %",
    "95 % band",
    "repeats",
    "Eq. 9 %",
    "paper measured %",
]


def prediction_rows(results: ReportResults) -> list[list[Any]]:
    """Fig. 19's speeds and Fig. 20's r/h: R'_Fz predicted with its band (Table 5's procedure,
    `table5_score`), nothing refitted per speed; the paper measured R' at 1 mm/s only (Table 5)
    and says the law does not change with the speed (Fig. 19)."""
    out = []
    for speed in SPEEDS:
        family = results["table5"] if speed == 1.0 else results["speeds"]
        summaries = [s for s in family.values() if run_speed(s) == speed]
        for r in table5_score(summaries).scored_rows:
            band = None if r.band is None else f"{r.band[0]:.1f} .. {r.band[1]:.1f}"
            measured = r.measured if speed == PAPER_TABLE5_SPEED else None
            out.append([speed, r.label.removeprefix("r/h "), r.sim, band, r.repeats, r.theory,
                        measured])  # fmt: skip
    return out


def score_summary_rows(table_scores: list[TableScore]) -> list[list[Any]]:
    rows = []
    for t in table_scores:
        rows.append(
            [
                t.table,
                t.quantity,
                t.rms_sim,
                t.rms_theory,
                t.resolution_pp,
                t.inside_text,
                "; ".join([*t.calibrated, *([t.calibrated_text] if t.calibrated_rows else [])])
                or "-",
            ]
        )
    return rows


def score_rows(t: TableScore) -> list[list[Any]]:
    return [
        [
            r.label + (" (calibrated)" if r.note == "calibrated" else ""),
            r.measured,
            r.theory,
            r.sim,
            _band_text(r),
            {True: "yes", False: "no", None: "-"}[r.inside],
            r.repeats,
        ]
        for r in t.rows
    ]


def _band_text(r: ScoreRow) -> str | None:
    """A row's 95 % band, or why it has none (one repeat spreads nothing)."""
    if r.band is not None:
        return f"{r.band[0]:.4g} .. {r.band[1]:.4g}"
    return "one repeat: no band" if r.sim is not None and r.repeats < 2 else None


def ablation_rows(results: ReportResults, plan: Plan) -> list[list[Any]]:
    """Per cause switched off: Table 5's R'_Fz per r/h and RMS against the paper (same draws
    as the full model's first repeats), and Table 1's for the anisotropy."""
    subset = [s for s in results["table5"].values() if run_seed(s) < plan.ablation_repeats]
    cases = [("none (the full model)", table5_score(subset))]
    cases += [(name, table5_score(fam.values())) for name, fam in results["ablations"].items()]
    cases.append((NORMAL_FORCE_ABLATION, table5_score(subset, hold_normal_force=True)))
    t1_full = point_contact_score("Table 1", results["table1"].values(), PAPER_TABLE1)
    t1_iso = point_contact_score("Table 1", results["table1_isotropic"].values(), PAPER_TABLE1)
    rows = []
    for name, score in cases:
        by = {r.label: r for r in score.rows}
        t1 = t1_iso if name.startswith("friction anisotropy") else t1_full
        rows.append(
            [
                name,
                by["linear F_z (N)"].sim,
                *[by[f"r/h {k:g}"].sim for k in PAPER_TABLE5],
                score.rms_sim,
                t1.rms_sim,
                float(np.median([r.sim for r in t1.rows if r.sim is not None])),
            ]
        )
    return rows


ABLATION_HEADER = [
    "cause switched off",
    "linear F_z (N)",
    *[f"R' r/h {k:g} (%)" for k in PAPER_TABLE5],
    "Table 5 RMS vs paper (pp)",
    "Table 1 k'/k RMS vs paper (pp)",
    "Table 1 median k'/k (%)",
]


def _rate_pct(summary: RunSummary, key: str) -> float:
    """An interference run's wrench pitch `key` over Eq. 39's h_W, in % (Table 4's R_h)."""
    value, theory_mm = summary_value(summary, key), summary_value(summary, "h_w_theory_mm")
    if value is None or not theory_mm:
        raise ValueError(f"{key}: the run has no reading ({summary.reason})")
    return 100 * value / theory_mm
