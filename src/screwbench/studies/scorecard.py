"""The scorecard: simulation against the paper's measurements and its theory, per table.

Per row: the paper's measurement, the paper's theory, the simulation's mean over the repeats
and the 95 % band of what the paper's own procedure would have measured in the simulated cell;
per table: RMS(sim - measured), RMS(theory - measured) and how many measurements lie inside the
band. Which numbers were calibrated (`CALIBRATED`) is marked; everything else is predicted from
the parameters of docs/cell_parameters.md and the draws of `UNKNOWNS`.

Table 5's band: the paper took the ratio of F_z means over 10 repeats; each simulated repeat
draws its own fixture error and sensor bias, so the band is the 2.5-97.5 % range of that ratio
over 2000 resamples of 10 repeats (linear and screw of a repeat share its draw). With fewer than
10 repeats the resamples take them all. Tables 1, 2 and 4: the repeats differ in the sensor's
noise, bias and drift only; the band is mean +- 1.96 sd of the repeats (a point with one).
"""

from __future__ import annotations

import math
from collections.abc import Iterable
from dataclasses import dataclass, field

import numpy as np

from screwbench import paper, theory
from screwbench.control import Screw, is_reference
from screwbench.experiments.base import (
    insertion_summary,
    paired_by_seed,
    run_r_over_h,
    run_seed,
    run_strategy,
    summary_value,
    window_fz,
)
from screwbench.experiments.point_contact import point_contact_summary
from screwbench.json_types import JsonLikeObject
from screwbench.sim.summary import RunSummary
from screwbench.studies.unknowns import CALIBRATED

BOOTSTRAP = 2000
PAPER_REPEATS = 10


@dataclass(frozen=True, kw_only=True)
class ScoreRow:
    """One row of a table's scorecard (percent)."""

    label: str
    measured: float | None
    theory: float | None
    sim: float | None
    band: tuple[float, float] | None
    repeats: int
    note: str = ""

    @property
    def inside(self) -> bool | None:
        if self.measured is None or self.band is None:
            return None
        return self.band[0] <= self.measured <= self.band[1]


@dataclass(frozen=True, kw_only=True)
class TableScore:
    """A table's rows and their summary."""

    table: str
    quantity: str
    rows: list[ScoreRow]
    calibrated: list[str] = field(default_factory=list)
    resolution_pp: float | None = None  # the measurement's own resolution (Table 5's R')
    unit: str = "pp"  # of the RMS: the quantity's (a percentage's differences are pp)
    # False: a reading shown beside the table's score, labelled, its RMS printed but not the
    # table's (Table 4's reversal peaks: they move with the time step)
    scored: bool = True

    @property
    def scored_rows(self) -> list[ScoreRow]:
        """The measured rows of the table's quantity: a calibrated row (fitted to its
        measurement, another unit) is reported apart, never in the RMS."""
        return [r for r in self.rows if r.note != "calibrated"]

    @property
    def calibrated_rows(self) -> list[ScoreRow]:
        return [r for r in self.rows if r.note == "calibrated"]

    @property
    def calibrated_text(self) -> str:
        """ "linear F_z (N): sim -11.09 against -11.12 measured (calibrated)", per such row."""
        return "; ".join(
            f"{r.label}: sim {_g(r.sim)} against {_g(r.measured)} measured (calibrated)"
            for r in self.calibrated_rows
        )

    def _diffs(self, attr: str) -> list[float]:
        return [
            getattr(r, attr) - r.measured
            for r in self.scored_rows
            if r.measured is not None and getattr(r, attr) is not None
        ]

    @property
    def rms_sim(self) -> float | None:
        d = self._diffs("sim")
        return math.sqrt(np.mean(np.square(d))) if d else None

    @property
    def rms_theory(self) -> float | None:
        d = self._diffs("theory")
        return math.sqrt(np.mean(np.square(d))) if d else None

    @property
    def inside(self) -> tuple[int, int]:
        flags = [r.inside for r in self.scored_rows if r.inside is not None]
        return sum(flags), len(flags)

    @property
    def inside_text(self) -> str:
        """ "3 of 5" measurements inside the band, or why there is no band to be inside."""
        inside, n = self.inside
        rows = self.scored_rows
        if n == 0 and rows and all(r.repeats < 2 for r in rows if r.sim is not None):
            return "one repeat: no band"
        return f"{inside} of {n}"

    def to_dict(self) -> JsonLikeObject:
        return {
            "table": self.table,
            "quantity": self.quantity,
            "unit": self.unit,
            "scored": self.scored,
            "rms_sim_pp": self.rms_sim,
            "rms_theory_pp": self.rms_theory,
            "rms_rows": [r.label for r in self.scored_rows],
            "resolution_pp": self.resolution_pp,
            "inside_band": list(self.inside),
            "calibrated": self.calibrated,
            "calibrated_rows": self.calibrated_text,
            "rows": [
                {
                    "label": r.label,
                    "measured": r.measured,
                    "theory": r.theory,
                    "sim": r.sim,
                    "band": list(r.band) if r.band else None,
                    "inside": r.inside,
                    "repeats": r.repeats,
                    "note": r.note,
                }
                for r in self.rows
            ],
        }


def table5_score(
    summaries: Iterable[RunSummary], *, hold_normal_force: bool = False, seed: int = 0
) -> TableScore:
    """Table 5's R'_Fz per r/h from a table5 family (run names from `grid_overrides`).

    Args:
        summaries: the family's summaries.
        hold_normal_force: the ablation of the normal-force change: each screw run's F_z is
            scaled by its repeat's linear contact normal force over its own (MuJoCo's contact
            forces, `mean_contact_normal_window_n`), leaving the friction coefficient's change.
        seed: the bootstrap's generator seed.
    """
    summaries = list(summaries)
    rng = np.random.default_rng(seed)
    rows = []
    linear = [insertion_summary(s) for s in summaries if _linear(s)]
    fz_lin = [fz for s in sorted(linear, key=run_seed) if (fz := window_fz(s)) is not None]
    rows.append(
        ScoreRow(
            label="linear F_z (N)",
            measured=paper.TABLE5_LINEAR_FZ_N,
            theory=None,
            sim=float(np.mean(fz_lin)) if fz_lin else None,
            band=_band_of_means(np.array(fz_lin), rng) if fz_lin else None,
            repeats=len(fz_lin),
            note="calibrated",
        )
    )
    for k, measured in paper.TABLE5.items():
        pairs = []
        screw = [insertion_summary(s) for s in _screw_at(summaries, k)]
        for lin, scr in paired_by_seed(screw, linear):
            fz_pair, fz = window_fz(lin), window_fz(scr)
            if fz_pair is None or fz is None:
                continue  # (paired_by_seed keeps only runs with both)
            if hold_normal_force:
                n_lin = lin.mean_contact_normal_window_n
                n_scr = scr.mean_contact_normal_window_n
                if n_lin and n_scr:
                    fz *= n_lin / n_scr
            pairs.append((fz_pair, fz))
        if not pairs:
            rows.append(
                ScoreRow(
                    label=f"r/h {k:g}",
                    measured=measured,
                    theory=100 * theory.axial_force_ratio(k),
                    sim=None,
                    band=None,
                    repeats=0,
                    note="no usable repeat",
                )
            )
            continue
        lin, scr = np.array(pairs).T
        rows.append(
            ScoreRow(
                label=f"r/h {k:g}",
                measured=measured,
                theory=100 * theory.axial_force_ratio(k),
                sim=100 * scr.mean() / lin.mean(),
                band=_band_of_ratios(lin, scr, rng),
                repeats=len(pairs),
            )
        )
    return TableScore(
        table="Table 5",
        quantity="R'_Fz (%): mean F_z screw / mean F_z linear, 22-28 mm, v_a 1 mm/s",
        rows=rows,
        calibrated=["linear F_z: " + CALIBRATED[("table5", "linear F_z")]],
        resolution_pp=paper.table5_resolution_pp(),
    )


def _g(value: float | None) -> str:
    return "-" if value is None else f"{value:.4g}"


def _linear(summary: RunSummary) -> bool:
    """Whether a run is the reference every ratio divides by (linear insertion)."""
    return is_reference(run_strategy(summary))


def _screw_at(summaries: list[RunSummary], k: float) -> list[RunSummary]:
    """The runs of the paper's screw insertion (Eq. 42) at r/h `k`."""
    return [s for s in summaries if run_strategy(s)[0] == Screw.name and run_r_over_h(s) == k]


def _resample(n: int, rng: np.random.Generator) -> np.ndarray:
    """Indices of `BOOTSTRAP` experiments of 10 repeats (all `n` if fewer), with replacement."""
    return rng.integers(0, n, size=(BOOTSTRAP, min(PAPER_REPEATS, n)))


def _band_of_ratios(lin: np.ndarray, scr: np.ndarray, rng) -> tuple[float, float]:
    idx = _resample(len(lin), rng)
    ratios = 100 * scr[idx].mean(axis=1) / lin[idx].mean(axis=1)
    return float(np.percentile(ratios, 2.5)), float(np.percentile(ratios, 97.5))


def _band_of_means(values: np.ndarray, rng) -> tuple[float, float]:
    means = values[_resample(len(values), rng)].mean(axis=1)
    return float(np.percentile(means, 2.5)), float(np.percentile(means, 97.5))


def _repeats_row(label: str, values: list[float], measured: float, theory: float | None):
    """A row of the repeats' `values`: their mean and 95 % band (`_spread`; none without)."""
    sim, band = _spread(values) if values else (None, None)
    return ScoreRow(label=label, measured=measured, theory=theory, sim=sim, band=band,
                    repeats=len(values))  # fmt: skip


def _spread(values: list[float]) -> tuple[float, tuple[float, float] | None]:
    """The mean and the 95 % band (mean +- 1.96 sd) of repeats; no band from one repeat."""
    mean = float(np.mean(values))
    if len(values) < 2:
        return mean, None
    sd = float(np.std(values, ddof=1))
    return mean, (mean - 1.96 * sd, mean + 1.96 * sd)


def point_contact_score(
    table: str, summaries: Iterable[RunSummary], paper_rows: dict[float, tuple]
) -> TableScore:
    """k'/k (%) per r/h of a point-contact family (Tables 1, 2): Eq. 40 from the sensor."""
    summaries = list(summaries)
    rows = []
    for k, (_, _, k_paper) in paper_rows.items():
        runs = [point_contact_summary(s) for s in _screw_at(summaries, k)]
        values = [100 * s.k_measured / k for s in runs if s.k_measured is not None]
        with_k = [s for s in runs if s.k_measured is not None]
        theory_k = with_k[0].k_theory if with_k and with_k[0].k_theory is not None else k
        rows.append(_repeats_row(f"k {k:g}", values, 100 * k_paper / k, 100 * theory_k / k))
    cal = ["median k'/k: " + CALIBRATED[("table1", "median k'/k")]] if table == "Table 1" else []
    return TableScore(
        table=table, quantity="k'/k (%) (Eq. 40 from the sensor)", rows=rows, calibrated=cal
    )


PAPER_TABLE4_HOLE_M = 0.030  # Section V.B: the aluminium hole, 30 mm x 60 mm

# Table 4's readings of a run: (f_a, M_t, h'_W) summary keys and what they are. The steady
# stroke ends are scored: they hold within 0.3 pp over the time step (0.5-0.0625 ms at r/h 1,
# docs/experiments.md, section 2); the reversal peaks, the paper's reading, move by several pp
# with it (a maximum of the spike where the friction turns axial), so they are shown beside.
TABLE4_READINGS = {
    "steady": ("fa_n", "mt_nm", "h_w_mm", "from the strokes' steady ends (scored)"),
    "peaks": (
        "fa_peak_n",
        "mt_peak_nm",
        "h_w_peaks_mm",
        "at the reversal peaks of F_z and M_z (the paper's reading; not converged in the time "
        "step: beside, not scored)",
    ),
}
TABLE4_SCORED = "steady"


def table4_score(summaries: Iterable[RunSummary], reading: str = TABLE4_SCORED) -> TableScore:
    """h'_W / h_W (%) per r/h of the taper peg's family (Table 4) in one of its
    `TABLE4_READINGS` (the scored one, or one beside it); theory 100 % (Eq. 39)."""
    summaries = list(summaries)
    _, _, key, what = TABLE4_READINGS[reading]
    rows = []
    for k, (_, _, hw_paper, h_paper) in paper.TABLE4.items():
        if k == 0:  # the paper's linear row: no wrench pitch
            continue
        values = [
            100 * value / h_w
            for s in _screw_at(summaries, k)
            if (value := summary_value(s, key)) is not None
            and (h_w := summary_value(s, "h_w_theory_mm"))
        ]
        rows.append(_repeats_row(f"r/h {k:g}", values, 100 * hw_paper / h_paper, 100.0))
    return TableScore(
        table="Table 4",
        quantity=f"h'_W / h_W (%) of the taper peg, {what}",
        rows=rows,
        scored=reading == TABLE4_SCORED,
    )


def table4_wrench_scores(
    summaries: Iterable[RunSummary], reading: str = TABLE4_SCORED
) -> list[TableScore]:
    """f_a (N) and M_t (N m) per row of Table 4 in one of its `TABLE4_READINGS`, the linear
    row included; theory: Eq. 9-10 on the paper's own linear f_a (f_a = mu_a / mu f_a,lin,
    M_t = mu_t / mu r_h f_a,lin; a taper's wedge term is not in it)."""
    summaries = list(summaries)
    fa_key, mt_key, _, what = TABLE4_READINGS[reading]
    fa_linear = paper.TABLE4[0.0][1]
    r_h = 0.5 * PAPER_TABLE4_HOLE_M

    def row(label: str, runs: list[RunSummary], key: str, measured: float, th: float) -> ScoreRow:
        values = [v for s in runs if (v := summary_value(s, key)) is not None]
        return _repeats_row(label, values, measured, th)

    linear = [s for s in summaries if _linear(s)]
    fa_rows = [row("linear", linear, fa_key, fa_linear, fa_linear)]
    mt_rows = []
    for k, (mt_paper, fa_paper, _, _) in paper.TABLE4.items():
        if k == 0:
            continue  # (the linear row: f_a above; it turns nothing)
        runs = _screw_at(summaries, k)
        fa_th = theory.axial_force_ratio(k) * fa_linear
        fa_rows.append(row(f"r/h {k:g}", runs, fa_key, fa_paper, fa_th))
        mt_th = theory.mu_tangential(1.0, k) * r_h * fa_linear
        mt_rows.append(row(f"r/h {k:g}", runs, mt_key, mt_paper, mt_th))
    scored = reading == TABLE4_SCORED
    return [
        TableScore(
            table="Table 4", quantity=f"f_a (N) {what}", rows=fa_rows, unit="N", scored=scored
        ),
        TableScore(
            table="Table 4", quantity=f"M_t (N m) {what}", rows=mt_rows, unit="N m", scored=scored
        ),
    ]
