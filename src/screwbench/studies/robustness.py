"""The robustness benchmark: the clearance-fit result away from any chosen operating point.

`scenarios/robustness.yaml` draws per sample a fixture error (tilt magnitude and azimuth, lateral
offset: the scenario's `misalignment.draw_*`), a clearance, a friction and an insertion speed,
and runs linear and screw at r/h 1 and 2 with the same draw. `analyse` turns the rows into what
the benchmark reports (`benchmarks/robustness.py`, docs/robustness.md):

- status counts per variant, and which "aborted" runs had a numerical cause (a MuJoCo warning,
  a non-finite state) rather than a physical one (a protective stop, a joint limit);
- the deepest penetration, in the summary window and anywhere, against the validity limit
  (`sim.validity.penetration_limit_m`);
- R'_Fz - Eq. 9 per draw (screw F_z over the same draw's linear F_z, valid inserted runs only),
  its spread over all draws and across eight 45 deg bins of the tilt azimuth;
- the stroke asymmetry: F_z while the peg turns positive against negative, each over the same
  draw's linear F_z (percentage points);
- the fraction of draws with no contact in the window, and with an F_z in the window the
  sensor does not resolve (`sim.validity`: no ratio is formed from either).
"""

from __future__ import annotations

import json
import math
from dataclasses import dataclass
from typing import TypedDict

import numpy as np

from screwbench.experiments.base import insertion_summary
from screwbench.jobs.store import Row, row_text
from screwbench.json_types import JsonLikeObject, as_float, as_object
from screwbench.sim.summary import InsertionSummary, RunSummary
from screwbench.sim.validity import penetration_limit_m

LINEAR = "linear"  # the sweep file's linear variant, the reference of every ratio
SCREWS = {"screw_1": 1.0, "screw_2": 2.0}  # variant -> r/h
AZIMUTH_BINS = 8
NUMERICAL = ("MuJoCo warning", "non-finite")


class AzimuthBin(TypedDict):
    """R'_Fz - Eq. 9 of the draws whose hole tilts toward one azimuth range."""

    lo_deg: float
    hi_deg: float
    draws: int
    mean_pp: float | None


class StrokeAsymmetry(TypedDict):
    """F_z while the peg turns positive minus negative, over the linear F_z (pp)."""

    mean: float | None
    mean_abs: float | None
    sd: float | None


class RatioStats(TypedDict):
    """A twisting variant's R'_Fz against Eq. 9 over the usable draws (`_ratio_stats`)."""

    r_over_h: float
    eq9_pct: float
    draws: int
    mean_pp: float | None
    sd_pp: float | None
    azimuth_bins: list[AzimuthBin]
    sd_of_azimuth_means_pp: float | None
    stroke_asymmetry_pp: StrokeAsymmetry
    deviation_pp: list[float]
    azimuth_deg: list[float]


@dataclass(frozen=True, kw_only=True)
class RobustnessReport:
    """What the benchmark reports (module docstring); `to_dict` for robustness.json."""

    draws: int
    statuses: dict[str, dict[str, int]]
    numerical_aborts: int
    max_penetration_um: float
    max_penetration_window_um: float
    over_limit_window: int
    over_limit_anywhere: int
    # of those anywhere: at rest under a wedge's load, the converged contact (valid)
    over_limit_at_rest: int
    runs: int
    ratio: dict[str, RatioStats]
    no_contact_fraction: dict[str, float]
    unresolved_fz_fraction: dict[str, float]

    def to_dict(self) -> JsonLikeObject:
        return dict(self.__dict__)


def _summary(row: Row) -> InsertionSummary | None:
    """The row's run summary (None for a failed job: it has none)."""
    raw = row.get("summary")
    if not isinstance(raw, str):
        return None
    return insertion_summary(RunSummary.from_json_dict(json.loads(raw)))


def _usable(summary: InsertionSummary) -> bool:
    return (
        summary.status == "inserted"
        and summary.checks is not None
        and summary.checks.valid
        and summary.mean_fz_window_n is not None
    )


Draw = tuple[str, int, InsertionSummary]  # (variant, sample, its run's summary)


def analyse(rows: list[Row]) -> RobustnessReport:
    """The benchmark's figures from a robustness sweep's rows (module docstring)."""
    statuses: dict[str, dict[str, int]] = {}
    summaries: list[Draw] = []
    numerical = 0
    for r in rows:
        variant, s = row_text(r, "variant"), _summary(r)
        counts = statuses.setdefault(variant, {})
        status = "failed" if s is None else s.status
        counts[status] = counts.get(status, 0) + 1
        if s is None:
            continue
        summaries.append((variant, int(as_float(r["sample"], "sample")), s))
        if s.status == "aborted" and any(n in s.reason for n in NUMERICAL):
            numerical += 1
    pen_any, pen_win, over_win, over_any, over_loaded = 0.0, 0.0, 0, 0, 0
    limit_mm = 1e3 * penetration_limit_m()
    for _, _, s in summaries:
        anywhere = s.max_penetration_mm
        window = s.max_penetration_window_mm or 0.0
        pen_any, pen_win = max(pen_any, anywhere), max(pen_win, window)
        over_win += window > limit_mm
        over_any += anywhere > limit_mm
        ref = s.refinement
        at_rest = ref is not None and ref.loaded_periods > 0 and not ref.unresolved_periods
        over_loaded += anywhere > limit_mm and at_rest
    by_sample = {(v, i): s for v, i, s in summaries}
    samples = sorted({i for _, i, _ in summaries})
    ratio = {v: _ratio_stats(by_sample, samples, v, k) for v, k in SCREWS.items()}
    no_contact = _fraction(summaries, statuses, "no contact")
    unresolved = _fraction(summaries, statuses, "axial force in the summary window")
    return RobustnessReport(
        draws=len(samples),
        statuses=statuses,
        numerical_aborts=numerical,
        max_penetration_um=1e3 * pen_any,
        max_penetration_window_um=1e3 * pen_win,
        over_limit_window=int(over_win),
        over_limit_anywhere=int(over_any),
        over_limit_at_rest=int(over_loaded),
        runs=len(rows),
        ratio=ratio,
        no_contact_fraction=no_contact,
        unresolved_fz_fraction=unresolved,
    )


def _fraction(
    summaries: list[Draw], statuses: dict[str, dict[str, int]], reason: str
) -> dict[str, float]:
    """Per variant, the share of runs invalid for `reason` (a prefix of the validity text)."""
    out = {}
    for variant in statuses:
        count = sum(statuses[variant].values())  # failed jobs too (they have no reasons)
        hits = [s for v, _, s in summaries
                if v == variant and any(reason in r for r in s.invalid_reasons)]  # fmt: skip
        out[variant] = len(hits) / count if count else math.nan
    return out


def _ratio_stats(
    by_sample: dict[tuple[str, int], InsertionSummary], samples: list[int], variant: str, k: float
) -> RatioStats:
    """R'_Fz - Eq. 9 (pp) per usable draw, by azimuth bin, and the stroke asymmetry."""
    eq9 = 100.0 / math.sqrt(1.0 + k * k)
    dev: list[float] = []
    azimuth: list[float] = []
    asym: list[float] = []
    for i in samples:
        lin, scr = by_sample.get((LINEAR, i)), by_sample.get((variant, i))
        if lin is None or scr is None or not (_usable(lin) and _usable(scr)):
            continue
        fz_lin, fz_scr = lin.mean_fz_window_n, scr.mean_fz_window_n
        if fz_lin is None or fz_scr is None:
            continue  # (not usable: `_usable`)
        dev.append(100.0 * fz_scr / fz_lin - eq9)
        pose = as_object(scr.hole_pose_error, "hole_pose_error")
        azimuth.append(as_float(pose["hole_tilt_azimuth_deg"], "hole_tilt_azimuth_deg"))
        pos, neg = scr.mean_fz_window_turning_pos_n, scr.mean_fz_window_turning_neg_n
        if pos is not None and neg is not None:
            asym.append(100.0 * (pos - neg) / fz_lin)
    dev_a, az = np.array(dev), np.array(azimuth)
    edges = np.linspace(0.0, 360.0, AZIMUTH_BINS + 1)
    bins: list[AzimuthBin] = []
    for lo, hi in zip(edges[:-1], edges[1:], strict=True):
        sel = dev_a[(az >= lo) & (az < hi)]
        bins.append(
            {
                "lo_deg": float(lo),
                "hi_deg": float(hi),
                "draws": int(sel.size),
                "mean_pp": float(sel.mean()) if sel.size else None,
            }
        )
    means = [b["mean_pp"] for b in bins if b["mean_pp"] is not None]
    return {
        "r_over_h": k,
        "eq9_pct": eq9,
        "draws": int(dev_a.size),
        "mean_pp": float(dev_a.mean()) if dev_a.size else None,
        "sd_pp": float(dev_a.std(ddof=1)) if dev_a.size > 1 else None,
        "azimuth_bins": bins,
        "sd_of_azimuth_means_pp": float(np.std(means, ddof=1)) if len(means) > 1 else None,
        "stroke_asymmetry_pp": {
            "mean": float(np.mean(asym)) if asym else None,
            "mean_abs": float(np.mean(np.abs(asym))) if asym else None,
            "sd": float(np.std(asym, ddof=1)) if len(asym) > 1 else None,
        },
        "deviation_pp": dev,
        "azimuth_deg": azimuth,
    }


def _number(value: float | None, spec: str) -> str:
    """`value` formatted, or "-" where there is none (an SD of a single draw)."""
    return "-" if value is None else format(value, spec)


def format_report(report: RobustnessReport) -> str:
    """The benchmark's printout."""
    lines = [f"robustness: {report.draws} draws, {report.runs} runs"]
    for variant, counts in report.statuses.items():
        text = ", ".join(f"{n} {s}" for s, n in sorted(counts.items()))
        lines.append(f"  {variant:8s} {text}")
    lines.append(f"  aborted from numerical causes: {report.numerical_aborts}")
    lines.append(
        f"  max penetration: {report.max_penetration_window_um:.2f} um in the window, "
        f"{report.max_penetration_um:.2f} um anywhere; over the limit "
        f"({1e6 * penetration_limit_m():g} um, the converged contact's): "
        f"{report.over_limit_window} runs in the window, "
        f"{report.over_limit_anywhere} anywhere ({report.over_limit_at_rest} of them at rest "
        "under a wedge's load: the converged contact)"
    )
    for variant, r in report.ratio.items():
        if not r["draws"]:
            lines.append(f"  {variant}: no usable draw")
            continue
        asym = r["stroke_asymmetry_pp"]
        lines.append(
            f"  {variant} (r/h {r['r_over_h']:g}, Eq. 9 {r['eq9_pct']:.1f} %): R' - Eq. 9 = "
            f"{_number(r['mean_pp'], '+.1f')} pp (SD {_number(r['sd_pp'], '.1f')} over "
            f"{r['draws']} draws; SD of the 8 azimuth-bin means "
            f"{_number(r['sd_of_azimuth_means_pp'], '.1f')}); +turn - -turn strokes "
            f"{_number(asym['mean'], '+.1f')} pp (mean |.| {_number(asym['mean_abs'], '.1f')})"
        )
    frac = ", ".join(f"{v} {100 * f:.0f} %" for v, f in report.no_contact_fraction.items())
    lines.append(f"  no contact in the window: {frac}")
    frac = ", ".join(f"{v} {100 * f:.0f} %" for v, f in report.unresolved_fz_fraction.items())
    lines.append(f"  contact, but an F_z the sensor does not resolve: {frac}")
    return "\n".join(lines)


def plot_report(report: RobustnessReport, path) -> None:
    """R'_Fz - Eq. 9 against the tilt azimuth, one marker per draw and r/h (robustness.png)."""
    from screwbench.outputs.plots import plt

    fig, ax = plt.subplots(figsize=(6.4, 4.0))
    for r in report.ratio.values():
        ax.plot(
            r["azimuth_deg"],
            r["deviation_pp"],
            "o",
            ms=3,
            alpha=0.6,
            label=f"r/h {r['r_over_h']:g}",
        )
    ax.axhline(0.0, color="k", lw=0.8)
    ax.set_xlabel("hole tilt azimuth (deg)")
    ax.set_ylabel("R'_Fz - Eq. 9 (pp)")
    ax.set_xlim(0, 360)
    ax.grid(alpha=0.3)
    ax.legend()
    fig.tight_layout()
    fig.savefig(path, dpi=120)
    plt.close(fig)


@dataclass(frozen=True, kw_only=True)
class ReferenceComparison:
    """A sweep's runs against the same draws at a reference step (`compare_with_reference`).

    Attributes:
        runs: runs present in both; draws: their draws.
        invalid: of those, the sweep's runs that are not valid.
        differ: (variant, draw, status, reference's status) where the statuses differ.
        ratio_pp: per twisting variant, R'_Fz minus the reference's (pp, the mean over the
            draws whose four runs are usable), and how many draws that is.
        linear_errors: the linear F_z over the reference's, less 1, per draw usable in both.
        wall_ratio, steps_ratio: summed `wall_time_s` and `mj_steps` over the reference's (None
            if the reference recorded none).
    """

    runs: int
    draws: int
    invalid: int
    differ: list[tuple[str, int, str, str]]
    ratio_pp: dict[str, tuple[float, float, float, int]]  # (R', reference's R', pp, draws)
    linear_errors: list[float]
    wall_ratio: float | None
    steps_ratio: float | None


def _by_run(rows: list[Row]) -> dict[tuple[str, int], InsertionSummary | None]:
    """Each row's summary (None for a failed job) by (variant, draw)."""
    return {
        (row_text(row, "variant"), int(as_float(row["sample"], "sample"))): _summary(row)
        for row in rows
    }


def compare_with_reference(rows: list[Row], reference: list[Row]) -> ReferenceComparison:
    """The sweep's runs `rows` against `reference`'s runs of the same draws: statuses, R'_Fz
    and the linear F_z (over the draws usable in both: `_usable`), and the cost."""
    runs, ref = _by_run(rows), _by_run(reference)
    keys = [k for k in sorted(ref) if k in runs]

    def status(s: InsertionSummary | None) -> str:
        return s.status if s is not None else "failed"

    def fz(
        table: dict[tuple[str, int], InsertionSummary | None], key: tuple[str, int]
    ) -> float | None:
        s = table.get(key)
        return s.mean_fz_window_n if s is not None and _usable(s) else None

    draws = sorted({i for _, i in keys})
    ratio_pp: dict[str, tuple[float, float, float, int]] = {}
    for variant in sorted({v for v, _ in keys} - {LINEAR}):
        pairs = []  # (the sweep's, the reference's) screw / linear F_z, draws usable in both
        for i in draws:
            mine, mine_lin = fz(runs, (variant, i)), fz(runs, (LINEAR, i))
            theirs, theirs_lin = fz(ref, (variant, i)), fz(ref, (LINEAR, i))
            if mine and mine_lin and theirs and theirs_lin:
                pairs.append((mine / mine_lin, theirs / theirs_lin))
        if pairs:
            mine = sum(p for p, _ in pairs) / len(pairs)
            theirs = sum(p for _, p in pairs) / len(pairs)
            ratio_pp[variant] = (100 * mine, 100 * theirs, 100 * (mine - theirs), len(pairs))
    linear_errors = []
    for i in draws:
        mine_lin, theirs_lin = fz(runs, (LINEAR, i)), fz(ref, (LINEAR, i))
        if mine_lin and theirs_lin:
            linear_errors.append(mine_lin / theirs_lin - 1)
    mine_s = [runs[k] for k in keys]
    theirs_s = [ref[k] for k in keys]

    def total(summaries: list[InsertionSummary | None], field: str) -> float:
        return sum(float(getattr(s, field)) for s in summaries if s is not None)

    def ratio(field: str) -> float | None:
        theirs_total = total(theirs_s, field)
        return total(mine_s, field) / theirs_total if theirs_total else None

    return ReferenceComparison(
        runs=len(keys),
        draws=len(draws),
        invalid=sum(s is None or not (s.checks is not None and s.checks.valid) for s in mine_s),
        differ=[
            (v, i, status(runs[v, i]), status(ref[v, i]))
            for v, i in keys
            if status(runs[v, i]) != status(ref[v, i])
        ],
        ratio_pp=ratio_pp,
        linear_errors=linear_errors,
        wall_ratio=ratio("wall_time_s"),
        steps_ratio=ratio("mj_steps"),
    )


def format_comparison(c: ReferenceComparison, reference: str) -> str:
    """The comparison's printout (`reference`: what the reference is, e.g. its step)."""
    lines = [
        f"  against {reference}, {c.runs} runs on {c.draws} draws: {c.invalid} default runs "
        f"invalid, {len(c.differ)} statuses differ",
        *(f"    {v} draw {i}: {a} (reference {b})" for v, i, a, b in c.differ),
        *(
            f"    {v}: R'_Fz {mine:.2f} % against {theirs:.2f} % ({pp:+.2f} pp, mean over "
            f"{n} draws)"
            for v, (mine, theirs, pp, n) in c.ratio_pp.items()
        ),
    ]
    if c.linear_errors:
        e = c.linear_errors
        lines.append(
            f"    linear F_z against the reference: mean {100 * sum(e) / len(e):+.2f} %, "
            f"worst {100 * max(e, key=abs):+.2f} % ({len(e)} draws)"
        )
    if c.wall_ratio is not None and c.steps_ratio is not None:
        lines.append(
            f"    cost against the reference: wall {c.wall_ratio:.2f}x, "
            f"MuJoCo steps {c.steps_ratio:.2f}x"
        )
    return "\n".join(lines)
