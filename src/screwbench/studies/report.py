"""`screwbench report`: the paper's three experiments, run (or reused) and set side by side.

Families (each a sweep folder under OUT/runs/, resumed by `screwbench.studies.jobs`):
- point contact: Table 1 (30 mm aluminium, 0.1 mm/s, eight r/h) and the three settings of
  Table 2 (Section V.A);
- interference: the Table 3 strokes on the paper's taper peg (Table 4) and on a straight peg
  where Eq. 35-36 hold in closed form (Section V.B);
- clearance: Table 5 with seeded repeats and the Fig. 19 speed study (Section V.C).

Writes report.md and a self-contained report.html (figures embedded), plus figures/*.png.
"""

from __future__ import annotations

import base64
import dataclasses
import html
import json
import time
from collections.abc import Callable
from dataclasses import dataclass
from pathlib import Path
from typing import Any

import numpy as np

from screwbench import paper, theory
from screwbench.errors import RunsFailedError
from screwbench.experiments.base import run_r_over_h, run_speed
from screwbench.experiments.clearance import Clearance
from screwbench.outputs.folders import claim_folder
from screwbench.outputs.plots import plt
from screwbench.outputs.timeseries import read_table
from screwbench.scenario import shipped_scenarios
from screwbench.sim.result import DEPTH, FZ, MZ
from screwbench.studies.grid import grid_overrides
from screwbench.studies.jobs import Job, run_jobs
from screwbench.studies.scorecard import (
    UNKNOWNS,
    TableScore,
    point_contact_score,
    table4_score,
    table5_score,
)

# Table 2's settings and the scenario of each.
TABLE2_SCENARIOS = {
    "30 mm aluminium, 0.05 mm/s": "point_contact_al30_slow.yaml",
    "30 mm steel, 0.1 mm/s": "point_contact_steel30.yaml",
    "40 mm steel, 0.1 mm/s": "point_contact_steel40.yaml",
}
PAPER_TABLE1, PAPER_TABLE4, PAPER_TABLE5 = paper.TABLE1, paper.TABLE4, paper.TABLE5
PAPER_TABLE2 = {s: (file, paper.TABLE2[s]) for s, file in TABLE2_SCENARIOS.items()}
TABLE5_R_OVER_H = [0, 0.6, 1.0, 1.5, 2.0]
SPEEDS = [0.5, 1.0, 2.0]


@dataclass(frozen=True)
class Plan:
    """How much of each family to run: repeats of Table 5 (each draws its fixture error and
    sensor bias: the scorecard's band), of the speed study, of each ablation, and of the
    point-contact and interference benches (their repeats differ in the sensor only)."""

    table5_repeats: int
    speed_repeats: int
    ablation_repeats: int = 10
    bench_repeats: int = 1
    command: str = "screwbench report"  # what made it, for the page

    @classmethod
    def of(cls, quick: bool, repeats: int | None = None) -> Plan:
        plan = cls(10, 1, 5, 1) if quick else cls(100, 3, 10, 3)
        command = "screwbench report" + (" --quick" if quick else "")
        if repeats is not None:
            plan = dataclasses.replace(
                plan, table5_repeats=repeats, ablation_repeats=min(repeats, plan.ablation_repeats)
            )
            command += f" --repeats {repeats}"
        return dataclasses.replace(plan, command=command)


# The ablation (docs/experiments.md): each candidate cause of the paper's departures from its
# theory switched off in turn, on the same draws as the full model.
ABLATIONS = {
    "twist loss (sensor and grasp torsion x100)": ["cell.tool_torsion_scale=100"],
    "friction anisotropy (isotropic mu)": ["cell.friction_anisotropy=1.0"],
    "axis offset (peg centred in the gripper)": ["misalignment.draw_peg_offset_mm=null"],
}
NORMAL_FORCE_ABLATION = "normal-force change under the screw (F_z scaled by N_linear / N_screw)"


def _summaries(rows: list[dict[str, Any]]) -> dict[str, dict[str, Any]]:
    return {r["name"]: json.loads(r["summary"]) for r in rows if r.get("status") != "failed"}


def _family(
    scenario: Path,
    grid: dict[str, list[Any]],
    repeats: int,
    out: Path,
    workers: int | None,
    progress: Callable[[str], None] | None,
    extra: tuple[str, ...] = (),
) -> dict[str, dict[str, Any]]:
    """Run (or reuse) a grid of `scenario` (`analysis.grid_overrides`: r/h 0 is linear), with
    the overrides `extra` on every run."""
    jobs = [Job(name, (*extra, *overrides)) for name, overrides in grid_overrides(grid, repeats)]
    rows = run_jobs(
        scenario,
        jobs,
        out,
        workers=workers,
        progress=None if progress is None else lambda r: progress(f"{out.name}/{r['name']}"),
    )
    failed = [f"{r['name']} ({r.get('reason', '')})" for r in rows if r.get("status") == "failed"]
    if failed:
        raise RunsFailedError(f"runs failed in {out}: {'; '.join(failed)}")
    return _summaries(rows)


def _first(k: float) -> str:
    """The run name of the first repeat at r/h = k (as `grid_overrides` names it)."""
    return f"r_over_h={k}_rep0"


def run_families(
    out: Path,
    plan: Plan,
    workers: int | None = None,
    progress: Callable[[str], None] | None = None,
) -> dict[str, Any]:
    """Run (or reuse) every family; return their summaries by family and run name."""
    runs = out / "runs"

    scenarios = shipped_scenarios()

    def family(file, grid, folder, repeats=1, extra=()):
        return _family(scenarios / file, grid, repeats, runs / folder, workers, progress, extra)

    k = "controller.r_over_h"
    bench = plan.bench_repeats
    results: dict[str, Any] = {
        "table1": family("point_contact.yaml", {k: list(PAPER_TABLE1)}, "table1", bench),
        "table1_isotropic": family(
            "point_contact.yaml",
            {k: list(PAPER_TABLE1)},
            "table1_isotropic",
            1,
            ("cell.friction_anisotropy=1.0",),
        ),
        "table2": {
            setting: family(file, {k: list(paper)}, f"table2_{file.removesuffix('.yaml')}", bench)
            for setting, (file, paper) in PAPER_TABLE2.items()
        },
    }
    for fit in ("taper", "straight"):
        results[fit] = family(
            f"interference_{fit}.yaml", {k: list(PAPER_TABLE4)}, f"interference_{fit}"
        )
    results["table5"] = family("table5.yaml", {k: TABLE5_R_OVER_H}, "table5", plan.table5_repeats)
    speeds = {"controller.insertion_speed_mm_s": [0.5, 2.0], k: TABLE5_R_OVER_H}
    results["speeds"] = family("table5.yaml", speeds, "speeds", plan.speed_repeats)
    results["ablations"] = {
        name: family(
            "table5.yaml",
            {k: TABLE5_R_OVER_H},
            f"ablation_{i}",
            plan.ablation_repeats,
            tuple(overrides),
        )
        for i, (name, overrides) in enumerate(ABLATIONS.items())
    }
    return results


# --- tables --------------------------------------------------------------------------------


def _point_contact_rows(
    summaries: dict[str, dict[str, Any]], paper: dict[float, tuple]
) -> list[list[Any]]:
    rows = []
    for k, (p_mt, p_ma, p_k) in paper.items():
        s = summaries[_first(k)]
        rows.append(
            [
                k,
                s["k_theory"],
                p_k,
                s["k_measured"],
                100 * p_k / k,
                100 * s["k_measured"] / k,
                s["mu_a_theory"],
                p_ma,
                s["mu_a"],
                100 * (s["mu_a"] / s["mu_a_theory"] - 1),
                s["mu_t_theory"],
                p_mt,
                s["mu_t"],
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


def _table4_rows(results: dict[str, Any]) -> list[list[Any]]:
    rows = []
    for k, (p_mt, p_fa, p_hw, p_h) in PAPER_TABLE4.items():
        t, s = results["taper"][_first(k)], results["straight"][_first(k)]
        rows.append(
            [
                "linear" if k == 0 else k,
                p_h,
                p_fa,
                p_mt,
                p_hw,
                100 * p_hw / p_h if p_h else None,
                t["fa_n"],
                t["mt_nm"],
                t["h_w_mm"],
                100 * t["h_w_mm"] / t["h_w_theory_mm"] if k else None,
                s["fa_theory_n"],
                s["fa_n"],
                s["mt_theory_nm"],
                s["mt_nm"],
                100 * s["h_w_mm"] / s["h_w_theory_mm"] if k else None,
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
    "taper f_a N",
    "taper M_t N m",
    "taper h'_W mm",
    "taper R_h %",
    "straight f_a Eq. 35 N",
    "straight f_a N",
    "straight M_t Eq. 36 N m",
    "straight M_t N m",
    "straight R_h %",
]


def _ratios(summaries: dict[str, dict[str, Any]], speed: float) -> list[list[Any]]:
    """R_Fz per r/h at one speed over the repeats: theory, paper, mean, std, difference, as the
    clearance experiment compares them (invalid runs never enter a ratio: `note` says why)."""
    rows = Clearance().comparison_rows(list(summaries.values()))
    by_k = {r["r_over_h"]: r for r in rows if r["insertion_speed_mm_s"] == speed}
    out = []
    for k in TABLE5_R_OVER_H:
        r = by_k[k]
        out.append(
            [
                "linear" if k == 0 else k,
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
    "R_Fz theory % (Eq. 9)",
    "R_Fz paper %",
    "R_Fz screwbench %",
    "std %",
    "sim-theory pp",
    "runs",
    "mean F_z N",
    "note",
]


# --- figures -------------------------------------------------------------------------------


def _fig_point_contact(results: dict[str, Any], path: Path) -> None:
    """Fig. 14(b): mu_a and mu_t against r/h."""
    fig, ax = plt.subplots(figsize=(7, 4.2), dpi=110)
    k1 = list(PAPER_TABLE1)
    sims = [results["table1"][_first(k)] for k in k1]
    mu = sims[0]["scenario"]["cell"]["friction"]
    ks = np.linspace(0, 4.2, 200)
    ax.plot(ks, [theory.mu_axial(mu, k) for k in ks], "C0-", lw=1, label="mu_a, Eq. 9")
    ax.plot(ks, [theory.mu_tangential(mu, k) for k in ks], "C1-", lw=1, label="mu_t, Eq. 10")
    ax.plot(k1, [s["mu_a"] for s in sims], "C0o", label="mu_a screwbench")
    ax.plot(k1, [s["mu_t"] for s in sims], "C1o", label="mu_t screwbench")
    ax.plot(k1, [PAPER_TABLE1[k][1] for k in k1], "C0x", label="mu_a paper (Table 1)")
    ax.plot(k1, [PAPER_TABLE1[k][0] for k in k1], "C1x", label="mu_t paper (Table 1)")
    ax.set_xlabel("screw parameter r/h")
    ax.set_ylabel("equivalent friction coefficient")
    ax.set_title("point contact, 30 mm aluminium, 0.1 mm/s (Fig. 14b)")
    ax.grid(alpha=0.3)
    ax.legend(fontsize=7, ncol=2)
    fig.tight_layout()
    fig.savefig(path)
    plt.close(fig)


def _timeseries(run_dir: Path) -> np.ndarray:
    return read_table(run_dir / "timeseries.csv")


def _fig_interference(out: Path, path: Path) -> None:
    """Fig. 17: f_a = -F_z and M_t = |M_z| against depth, linear and two strokes (taper)."""
    fig, (ax_f, ax_m) = plt.subplots(2, 1, figsize=(7, 5.5), dpi=110, sharex=True)
    for k, color in ((0.0, "C0"), (1.0, "C1"), (4.0, "C2")):
        table = _timeseries(out / "runs" / "interference_taper" / "runs" / _first(k))
        label = "linear" if k == 0 else f"r/h {k:g}"
        ax_f.plot(table[:, DEPTH], -table[:, FZ], color=color, lw=0.7, label=label)
        ax_m.plot(table[:, DEPTH], np.abs(table[:, MZ]), color=color, lw=0.7)
    ax_f.set_ylabel("f_a = -F_z (N)")
    ax_m.set_ylabel("M_t = |M_z| (N m)")
    ax_m.set_xlabel("tip depth (mm)")
    ax_f.set_title("interference fit, rubber taper peg, v_a 2 mm/s, 1.11 Hz (Fig. 17)")
    for a in (ax_f, ax_m):
        a.grid(alpha=0.3)
        a.set_xlim(left=0)
    ax_f.legend(fontsize=8)
    fig.tight_layout()
    fig.savefig(path)
    plt.close(fig)


def _fig_clearance(out: Path, path: Path) -> None:
    """Fig. 19(a): F_z against depth, linear and screw, the three stages marked."""
    fig, ax = plt.subplots(figsize=(8, 4.5), dpi=110)
    folder = out / "runs" / "table5" / "runs"
    contact = 0.0
    for k, color in zip(TABLE5_R_OVER_H, ("k", "C0", "C1", "C2", "C3"), strict=True):
        table = _timeseries(folder / _first(k))
        label = "linear" if k == 0 else f"screw r/h {k:g}"
        ax.plot(table[:, DEPTH], table[:, FZ], color=color, lw=0.6, label=label)
        if k == 0:  # large contact from where the linear push first exceeds 1 N
            pushed = np.flatnonzero((table[:, DEPTH] > 0) & (table[:, FZ] < -1.0))
            contact = float(table[pushed[0], DEPTH]) if len(pushed) else 0.0
    stages = ((-1.0, 0.0, "I"), (0.0, contact, "II"), (contact, 30.0, "III"))
    for x0, x1, text in stages:
        ax.axvspan(x0, x1, color="0.96" if text == "II" else "0.9", zorder=0)
        ax.text(0.5 * (x0 + x1), 0.02, text, transform=ax.get_xaxis_transform(), ha="center")
    ax.set_xlim(-2, 31)
    ax.set_xlabel("depth below the chamfer (mm): I chamfer cross, II small, III large contact")
    ax.set_ylabel("F_z on the peg (N)")
    ax.set_title("clearance fit, v_a = 1 mm/s (Fig. 19a)")
    ax.grid(alpha=0.3)
    ax.legend(fontsize=8, ncol=3)
    fig.tight_layout()
    fig.savefig(path)
    plt.close(fig)


# --- scorecard, unknowns, ablation ---------------------------------------------------------


def scores(results: dict[str, Any]) -> list[TableScore]:
    """The scorecard of Tables 1, 2, 4, 5 (`studies.scorecard`)."""
    out = [point_contact_score("Table 1", results["table1"].values(), PAPER_TABLE1)]
    for setting, (_, rows) in PAPER_TABLE2.items():
        out.append(
            point_contact_score(f"Table 2, {setting}", results["table2"][setting].values(), rows)
        )
    out.append(table4_score(results["taper"].values()))
    out.append(table5_score(results["table5"].values()))
    return out


SCORE_SUMMARY_HEADER = [
    "table",
    "quantity",
    "RMS sim - measured (pp)",
    "RMS theory - measured (pp)",
    "measured inside the sim's 95 % band",
    "calibrated",
]
SCORE_HEADER = ["row", "measured", "theory", "sim mean", "sim 95 % band", "inside", "repeats"]


def _score_summary_rows(table_scores: list[TableScore]) -> list[list[Any]]:
    rows = []
    for t in table_scores:
        inside, n = t.inside
        rows.append(
            [
                t.table,
                t.quantity,
                t.rms_sim,
                t.rms_theory,
                f"{inside} of {n}",
                "; ".join(t.calibrated) or "-",
            ]
        )
    return rows


def _score_rows(t: TableScore) -> list[list[Any]]:
    return [
        [
            r.label + (" (calibrated)" if r.note == "calibrated" else ""),
            r.measured,
            r.theory,
            r.sim,
            None if r.band is None else f"{r.band[0]:.4g} .. {r.band[1]:.4g}",
            {True: "yes", False: "no", None: "-"}[r.inside],
            r.repeats,
        ]
        for r in t.rows
    ]


UNKNOWNS_HEADER = ["quantity", "value or range", "source", "kind"]


def ablation_rows(results: dict[str, Any], plan: Plan) -> list[list[Any]]:
    """Per cause switched off: Table 5's R'_Fz per r/h and RMS against the paper (same draws
    as the full model's first repeats), and Table 1's for the anisotropy."""
    subset = [
        s
        for s in results["table5"].values()
        if s["scenario"]["run"]["seed"] < plan.ablation_repeats
    ]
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


def _fig_wrench_vs_depth(
    runs: list[tuple[str, np.ndarray, str, str]], title: str, path: Path
) -> None:
    """Fig. 19 / 20: the six wrench components against depth, runs overlaid, stages marked."""
    from screwbench.sim.result import WRENCH

    fig, axes = plt.subplots(3, 2, figsize=(11, 8), dpi=100, sharex=True)
    names = ["F_x (N)", "F_y (N)", "F_z (N)", "M_x (N m)", "M_y (N m)", "M_z (N m)"]
    linear = next(t for _, t, _, style in runs if style == "--")
    rim_in = 0.7  # mm: the rim below the walls' top (end of the chamfer crossing)
    pushed = np.flatnonzero((linear[:, DEPTH] > rim_in) & (linear[:, FZ] < -1.0))
    contact = float(linear[pushed[0], DEPTH]) if len(pushed) else rim_in
    for i, ax in enumerate(axes.T.ravel()):
        for label, table, color, style in runs:
            ax.plot(
                table[:, DEPTH], table[:, WRENCH][:, i], style, color=color, lw=0.6, label=label
            )
        for x0, x1, text in ((-1.0, rim_in, "I"), (rim_in, contact, "II"), (contact, 30.0, "III")):
            ax.axvspan(x0, x1, color={"I": "0.85", "II": "0.95", "III": "0.9"}[text], zorder=0)
            ax.text(
                0.5 * (x0 + x1),
                0.9,
                text,
                transform=ax.get_xaxis_transform(),
                ha="center",
                fontsize=7,
            )
        ax.set_ylabel(names[i])
        ax.grid(alpha=0.3)
        ax.set_xlim(-1.5, 30.5)
    for ax in axes[-1]:
        ax.set_xlabel("depth (mm): I chamfer crossing, II small contact, III large contact")
    axes[0, 0].legend(fontsize=7, ncol=2)
    fig.suptitle(title)
    fig.tight_layout()
    fig.savefig(path)
    plt.close(fig)


def _run_of(
    folder: Path, summaries: dict[str, dict[str, Any]], speed: float, k: float
) -> np.ndarray:
    """The timeseries of the first repeat at (speed, r/h) of a family."""
    for name, s in summaries.items():
        if s["scenario"]["run"]["seed"] == 0 and run_speed(s) == speed and run_r_over_h(s) == k:
            return _timeseries(folder / name)
    raise KeyError(f"no run at v_a {speed} and r/h {k} in {folder}")


def _fig_19_20(out: Path, results: dict[str, Any], figs: Path) -> None:
    t5, sp = out / "runs" / "table5" / "runs", out / "runs" / "speeds" / "runs"
    runs19 = []
    for speed, color in ((0.5, "C0"), (1.0, "C1"), (2.0, "C2")):
        folder, fam = (t5, results["table5"]) if speed == 1.0 else (sp, results["speeds"])
        runs19.append((f"linear {speed:g} mm/s", _run_of(folder, fam, speed, 0.0), color, "--"))
        runs19.append(
            (f"screw r/h 1, {speed:g} mm/s", _run_of(folder, fam, speed, 1.0), color, "-")
        )
    _fig_wrench_vs_depth(
        runs19, "Fig. 19: linear (dashed) and screw r/h 1 at v_a 0.5, 1, 2 mm/s", figs / "fig19.png"
    )
    runs20 = [("linear", _run_of(t5, results["table5"], 1.0, 0.0), "k", "--")]
    for k, color in zip(PAPER_TABLE5, ("C0", "C1", "C2", "C3"), strict=True):
        runs20.append((f"screw r/h {k:g}", _run_of(t5, results["table5"], 1.0, k), color, "-"))
    _fig_wrench_vs_depth(
        runs20,
        "Fig. 20: linear (dashed) and screw at r/h 0.6, 1, 1.5, 2, v_a 1 mm/s",
        figs / "fig20.png",
    )


# --- output --------------------------------------------------------------------------------


def _cell(value: Any) -> str:
    if value is None:
        return "-"
    if isinstance(value, float):
        if abs(value) < 1e-6:
            return "0"
        if abs(value) >= 100:
            return f"{value:.1f}"
        return f"{value:.4g}"
    return str(value)


def _md_table(header: list[str], rows: list[list[Any]]) -> str:
    lines = ["| " + " | ".join(header) + " |", "|" + "---|" * len(header)]
    lines += ["| " + " | ".join(_cell(v) for v in row) + " |" for row in rows]
    return "\n".join(lines)


def _html_table(header: list[str], rows: list[list[Any]]) -> str:
    head = "".join(f"<th>{html.escape(h)}</th>" for h in header)
    body = "".join(
        "<tr>"
        + "".join(
            f"<td{'' if isinstance(v, int | float) or v is None else ' class=t'}>"
            f"{html.escape(_cell(v))}</td>"
            for v in row
        )
        + "</tr>"
        for row in rows
    )
    return f"<table><tr>{head}</tr>{body}</table>"


Section = tuple[str, str, list[tuple[list[str], list[list[Any]]]], str | None]


def write_report(out: Path, results: dict[str, Any], plan: Plan, elapsed_s: float) -> Path:
    """report.md, report.html and figures/ from the families' results."""
    figs = out / "figures"
    figs.mkdir(parents=True, exist_ok=True)
    _fig_point_contact(results, figs / "mu_vs_r_over_h.png")
    _fig_interference(out, figs / "interference_vs_depth.png")
    _fig_clearance(out, figs / "fz_vs_depth_clearance.png")
    _fig_19_20(out, results, figs)
    intro = (
        f"Generated by `{plan.command}` "
        f"in {elapsed_s:.0f} s. Paper: 'Screw Insertion Method in Peg-in-Hole Assembly for "
        "Axial Friction Reduction' (Section V)."
    )
    _write_pages(out, figs, intro, _sections(results, plan))
    (out / "report.json").write_text(json.dumps(_headline(results, plan), indent=2) + "\n")
    return out / "report.html"


def _sections(results: dict[str, Any], plan: Plan) -> list[Section]:
    """(heading, text, [(header, rows)], figure) of each section of the report."""
    table_scores = scores(results)
    return [
        (
            "Scorecard: simulation, the paper's measurements and its theory",
            "Per table the RMS of (simulation - measurement) and of (theory - measurement), and "
            "how many measurements lie inside the simulation's 95 % band (Table 5: what the "
            "paper's 10-repeat ratio of means gives over 2000 resamples of the simulated repeats, "
            "each drawing its fixture error and sensor bias; Tables 1, 2, 4: mean +- 1.96 sd of "
            "the repeats, which differ in the sensor only). Two scalars are calibrated, each "
            "against one measurement, marked below; everything else is predicted "
            "(docs/experiments.md).",
            [(SCORE_SUMMARY_HEADER, _score_summary_rows(table_scores))]
            + [([f"{t.table}: row", *SCORE_HEADER[1:]], _score_rows(t)) for t in table_scores],
            None,
        ),
        (
            "What the paper does not give",
            "Every unknown: its value or range, the source, and whether it is set from a source, "
            "drawn per repeat, or calibrated (at most two).",
            [(UNKNOWNS_HEADER, [list(u) for u in UNKNOWNS])],
            None,
        ),
        (
            f"Ablation: each candidate cause switched off ({plan.ablation_repeats} repeats, "
            "the same draws)",
            "Twist loss: the sensor's and the grasp's torsion made 100x stiffer. Anisotropy: "
            "isotropic friction (Table 1 run again). Normal-force change: each screw run's F_z "
            "divided by its own contact normal force and multiplied by its repeat's linear one "
            "(MuJoCo's contact forces). Axis offset: the peg centred in the gripper.",
            [(ABLATION_HEADER, ablation_rows(results, plan))],
            None,
        ),
        (
            "Fig. 19: the wrench against depth at three speeds",
            "First repeat of each; stages: I chamfer crossing (top face to the rim inside the "
            "bore), II small contact, III large contact (from the linear push exceeding 1 N).",
            [],
            "fig19.png",
        ),
        (
            "Fig. 20: the wrench against depth at four r/h",
            "First repeat of each, v_a = 1 mm/s.",
            [],
            "fig20.png",
        ),
        (
            "Table 1: point contact, 30 mm aluminium peg, v_a = 0.1 mm/s",
            "Eq. 40 applied to the F/T readings of a slide along a plane tilted beta0 = 0.5 deg "
            "(theta0 calibrated on the linear stage). Theory: Eq. 12 with alpha = beta0.",
            [(POINT_HEADER, _point_contact_rows(results["table1"], PAPER_TABLE1))],
            "mu_vs_r_over_h.png",
        ),
        (
            "Table 2: velocity, material and radius",
            "Each setting's mu is the resultant sqrt(mu_a^2 + mu_t^2) of its rows in the paper.",
            [
                (
                    [f"{setting}: " + POINT_HEADER[0], *POINT_HEADER[1:]],
                    _point_contact_rows(results["table2"][setting], paper_rows),
                )
                for setting, (_, paper_rows) in PAPER_TABLE2.items()
            ],
            None,
        ),
        (
            "Table 4: interference fit, 65 Shore A rubber peg, v_a = 2 mm/s, 1.11 Hz",
            "Taper 29 -> 34 mm over 40 mm and a straight 30.3 mm peg into a rigid 30 mm hole, "
            "16 mm deep, position control; f_a and M_t at the end of the stroke (steady part of "
            "the last cycle). The taper's f_a includes the wedge term tan(alpha) N that no screw "
            "removes, which keeps its R_h below the straight peg's. R_h = h'_W / h_W.",
            [(TABLE4_HEADER, _table4_rows(results))],
            "interference_vs_depth.png",
        ),
        (
            f"Table 5: clearance fit, v_a = 1 mm/s, {plan.table5_repeats} seeded repeats",
            "Mean F_z over 22-28 mm; R_Fz = screw / linear; std of the paired ratios (each "
            "repeat's screw over its own linear run: the same drawn fixture error and sensor).",
            [(TABLE5_HEADER, _ratios(results["table5"], 1.0))],
            "fz_vs_depth_clearance.png",
        ),
        (
            f"Fig. 19: speed study ({plan.speed_repeats} repeat(s) per point)",
            "The reduction law at v_a = 0.5 and 2 mm/s.",
            [
                ([f"v_a = {v:g} mm/s: r/h", *TABLE5_HEADER[1:]], _ratios(results["speeds"], v))
                for v in (0.5, 2.0)
            ],
            None,
        ),
    ]


def _write_pages(out: Path, figs: Path, intro: str, sections: list[Section]) -> None:
    """report.md and the self-contained report.html (figures embedded)."""
    title = "screwbench validation report"
    md = [f"# {title}", "", intro, ""]
    page = [
        "<!doctype html><html><head><meta charset='utf-8'>",
        f"<title>{title}</title><style>body{{font-family:sans-serif;max-width:1200px;margin:auto}}"
        "table{border-collapse:collapse;font-size:12px;margin:8px 0}"
        "td,th{border:1px solid #bbb;padding:2px 6px;text-align:right}td.t{text-align:left}"
        "</style></head><body>",
        f"<h1>{title}</h1><p>{html.escape(intro)}</p>",
    ]
    for heading, text, tables, fig in sections:
        md += [f"## {heading}", "", text, ""]
        page += [f"<h2>{html.escape(heading)}</h2><p>{html.escape(text)}</p>"]
        for header, rows in tables:
            md += [_md_table(header, rows), ""]
            page.append(_html_table(header, rows))
        if fig:
            md += [f"![{fig}](figures/{fig})", ""]
            data = base64.b64encode((figs / fig).read_bytes()).decode()
            page.append(f"<img alt='{fig}' src='data:image/png;base64,{data}'>")
    page.append("</body></html>")
    (out / "report.md").write_text("\n".join(md) + "\n")
    (out / "report.html").write_text("\n".join(page) + "\n")


def _headline(results: dict[str, Any], plan: Plan) -> dict[str, Any]:
    """The numbers the issue's criteria name, in one place (also for tests)."""
    t1 = _point_contact_rows(results["table1"], PAPER_TABLE1)
    t2 = {s: _point_contact_rows(results["table2"][s], p) for s, (_, p) in PAPER_TABLE2.items()}
    t4 = _table4_rows(results)
    t5 = _ratios(results["table5"], 1.0)
    return {
        "table1_k_ratio_pct": [r[5] for r in t1],
        "table1_mu_a_error_pct": [r[9] for r in t1],
        "table2_k_ratio_pct": {s: [r[5] for r in rows] for s, rows in t2.items()},
        "straight_rh_pct": [r[14] for r in t4[1:]],
        "taper_fa_n": [r[6] for r in t4],
        "taper_mt_nm": [r[7] for r in t4],
        "table5_diff_pp": [r[5] for r in t5[1:]],
        "table5_std_pct": [r[4] for r in t5[1:]],
        "speeds_diff_pp": {
            v: [r[5] for r in _ratios(results["speeds"], v)[1:]] for v in SPEEDS[::2]
        },
        "table5_repeats": plan.table5_repeats,
        "scorecard": [t.to_dict() for t in scores(results)],
        "ablation": [
            dict(zip(ABLATION_HEADER, row, strict=True)) for row in ablation_rows(results, plan)
        ],
    }


def build_report(
    out: Path,
    quick: bool = False,
    workers: int | None = None,
    progress=None,
    repeats: int | None = None,
) -> Path:
    """Run or reuse the families and write the report into the report folder `out` (new,
    empty, or a screwbench report folder: `outputs.folders`). A finished run is reused only if
    its fingerprint still matches (`studies.jobs`). `repeats`: Table 5's repeats (default 100,
    10 with `quick`)."""
    start = time.perf_counter()
    out = claim_folder(Path(out), "report")
    plan = Plan.of(quick, repeats)
    results = run_families(out, plan, workers, progress)
    return write_report(out, results, plan, time.perf_counter() - start)
