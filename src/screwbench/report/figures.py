"""The report's figures: R'_Fz against r/h (`fig_ratio`), Fig. 14(b) (mu_a, mu_t against
r/h), Fig. 17 (the interference fit against depth), Fig. 19(a) (F_z against depth, the stages
marked), Fig. 19 and 20 (the wrench against depth at three speeds and four r/h)."""

from __future__ import annotations

from collections.abc import Callable
from pathlib import Path

import numpy as np

from screwbench import theory
from screwbench.control import REFERENCE, strategy_for
from screwbench.experiments.base import (
    run_r_over_h,
    run_seed,
    run_speed,
    run_strategy,
    summary_value,
)
from screwbench.experiments.clearance import Clearance, ratio_figure
from screwbench.experiments.interference import sliding_friction, taper_slope
from screwbench.experiments.point_contact import point_contact_summary
from screwbench.json_types import as_float, as_object
from screwbench.outputs.plots import plot_ratio_vs_r_over_h, plt
from screwbench.outputs.timeseries import read_table
from screwbench.report.families import (
    PAPER_TABLE1,
    PAPER_TABLE4,
    PAPER_TABLE5,
    TABLE5_R_OVER_H,
    Family,
    ReportResults,
    first_run,
)
from screwbench.scenario import scenario_from_dict
from screwbench.sim.result import DEPTH, FZ, MZ, WRENCH
from screwbench.sim.summary import RunSummary
from screwbench.studies.sensitivity import SensitivityEntry


def fig_ratio(results: ReportResults, path: Path) -> None:
    """The main result: R'_Fz against r/h at each speed (Table 5's repeats and the speed
    study's), bands from the repeats, Eq. 9 and the paper's Table 5 points (the sweep's figure,
    `experiments.clearance.ratio_figure`)."""
    summaries = [*results["table5"].values(), *results["speeds"].values()]
    plot_ratio_vs_r_over_h(ratio_figure(Clearance().setting_groups(summaries)), path)


def fig_point_contact(results: ReportResults, path: Path) -> None:
    """Fig. 14(b): mu_a and mu_t against r/h."""
    fig, ax = plt.subplots(figsize=(7, 4.2), dpi=110)
    k1 = list(PAPER_TABLE1)
    sims = [point_contact_summary(results["table1"][first_run(k)]) for k in k1]
    cell = as_object(sims[0].scenario["cell"], "scenario.cell")
    mu = as_float(cell["friction"], "cell.friction")
    ks = np.linspace(0, 4.2, 200)
    ax.plot(ks, [theory.mu_axial(mu, k) for k in ks], "C0-", lw=1, label="mu_a, Eq. 9")
    ax.plot(ks, [theory.mu_tangential(mu, k) for k in ks], "C1-", lw=1, label="mu_t, Eq. 10")
    ax.plot(k1, [_nan(s.mu_a) for s in sims], "C0o", label="mu_a screwbench")
    ax.plot(k1, [_nan(s.mu_t) for s in sims], "C1o", label="mu_t screwbench")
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


def fig_interference(out: Path, path: Path) -> None:
    """Fig. 17: f_a = -F_z and M_t = |M_z| against depth, linear and two strokes (taper)."""
    fig, (ax_f, ax_m) = plt.subplots(2, 1, figsize=(7, 5.5), dpi=110, sharex=True)
    for k, color in ((0.0, "C0"), (1.0, "C1"), (4.0, "C2")):
        table = _timeseries(out / "runs" / "interference_taper" / "runs" / first_run(k))
        label = REFERENCE if strategy_for(k) == REFERENCE else f"r/h {k:g}"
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


def fig_table4(summaries: list[RunSummary], path: Path) -> None:
    """Table 4's matching rate against r/h (the paper's, the simulation's at the peaks and from
    the steady ends, the taper's wedge estimate mu_a / (mu_a + tan alpha)), and each reversal's
    wind-up 2 M_t / k_t beside the stroke it takes out of; means over the repeats."""
    runs = [s for s in summaries if run_r_over_h(s) > 0]
    screw = sorted({run_r_over_h(s) for s in runs})

    def mean(value: Callable[[RunSummary], float | None], k: float) -> float:
        values = [v for s in runs if run_r_over_h(s) == k and (v := value(s)) is not None]
        return float(np.mean(values)) if values else float("nan")

    def rate(key: str) -> Callable[[RunSummary], float | None]:
        def of(s: RunSummary) -> float | None:
            value, theory_mm = summary_value(s, key), summary_value(s, "h_w_theory_mm")
            return None if value is None or theory_mm is None else 100 * value / theory_mm

        return of

    fig, (ax_r, ax_w) = plt.subplots(1, 2, figsize=(10, 4.2), dpi=110)
    paper_k = [k for k in PAPER_TABLE4 if k > 0]
    ax_r.plot(paper_k, [100 * PAPER_TABLE4[k][2] / PAPER_TABLE4[k][3] for k in paper_k], "kx",
              ms=8, label="paper (Table 4)")  # fmt: skip
    ax_r.plot(screw, [mean(rate("h_w_peaks_mm"), k) for k in screw], "C1o-",
              label="at the peaks (the paper's reading)")  # fmt: skip
    ax_r.plot(screw, [mean(rate("h_w_mm"), k) for k in screw], "C0s-", label="steady ends")
    if runs:
        scenario = scenario_from_dict(runs[0].scenario)
        tan_alpha, ks = taper_slope(scenario), np.linspace(0.05, max(screw), 100)
        mu_a = [theory.mu_axial(sliding_friction(scenario, k), k) for k in ks]
        label = f"wedge: mu_a / (mu_a + tan alpha), tan alpha {tan_alpha:.3g}"
        ax_r.plot(ks, [100 * m / (m + tan_alpha) for m in mu_a], "C2:", label=label)
    ax_r.axhline(100, color="0.5", lw=0.8, ls="--", label="Eq. 39")
    ax_r.set_xlabel("screw parameter r/h")
    ax_r.set_ylabel("R_h = h'_W / h_W (%)")
    ax_r.set_title("Table 4: matching rate of the taper peg")
    ax_w.semilogy(screw, [mean(lambda s: summary_value(s, "stroke_deg"), k) for k in screw],
                  "C0o-", label="stroke")  # fmt: skip
    ax_w.semilogy(screw, [mean(lambda s: summary_value(s, "windup_deg"), k) for k in screw], "C3s-",
                  label="wind-up 2 M_t / k_t of the chain and the body")  # fmt: skip
    ax_w.set_xlabel("screw parameter r/h")
    ax_w.set_ylabel("angle per reversal (deg)")
    ax_w.set_title("what each reversal undoes before the interface turns")
    for a in (ax_r, ax_w):
        a.grid(alpha=0.3)
        a.legend(fontsize=7)
    fig.tight_layout()
    fig.savefig(path)
    plt.close(fig)


def fig_clearance(out: Path, path: Path) -> None:
    """Fig. 19(a): F_z against depth, linear and screw, the three stages marked."""
    fig, ax = plt.subplots(figsize=(8, 4.5), dpi=110)
    folder = out / "runs" / "table5" / "runs"
    contact = 0.0
    for k, color in zip(TABLE5_R_OVER_H, ("k", "C0", "C1", "C2", "C3"), strict=True):
        table = _timeseries(folder / first_run(k))
        linear = strategy_for(k) == REFERENCE
        label = REFERENCE if linear else f"screw r/h {k:g}"
        ax.plot(table[:, DEPTH], table[:, FZ], color=color, lw=0.6, label=label)
        if linear:  # large contact from where the linear push first exceeds 1 N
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


def _fig_wrench_vs_depth(
    runs: list[tuple[str, np.ndarray, str, str]], title: str, path: Path
) -> None:
    """Fig. 19 / 20: the six wrench components against depth, runs overlaid, stages marked."""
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


def _run_of(folder: Path, summaries: Family, speed: float, k: float) -> np.ndarray:
    """The timeseries of the first repeat at (speed, r/h) of a family."""
    for name, s in summaries.items():
        key = run_strategy(s)
        wanted = key[0] == strategy_for(k) and run_r_over_h(s) == k
        if run_seed(s) == 0 and run_speed(s) == speed and wanted:
            return _timeseries(folder / name)
    raise KeyError(f"no run at v_a {speed} and r/h {k} in {folder}")


def fig_19_20(out: Path, results: ReportResults, figs: Path) -> None:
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


def fig_sensitivity(entries: list[SensitivityEntry], path: Path) -> None:
    """A tornado chart: per unknown, the change of R'_Fz at r/h 1 and 2 (pp) and of the linear
    F_z (%) from the low to the high end of its range, the largest on top."""
    order = sorted(
        entries,
        key=lambda e: abs(e["r/h 2"]["change_pp"] or 0) + abs(e["r/h 1"]["change_pp"] or 0),
    )
    labels = [e["unknown"] for e in order]
    panels = [
        ("R'_Fz at r/h 1: change, pp", [e["r/h 1"]["change_pp"] for e in order]),
        ("R'_Fz at r/h 2: change, pp", [e["r/h 2"]["change_pp"] for e in order]),
        ("linear F_z: change, %", [e["linear_fz_n"]["change_pct"] for e in order]),
    ]
    fig, axes = plt.subplots(1, 3, figsize=(13, 0.35 * len(order) + 1.6), dpi=110, sharey=True)
    y = np.arange(len(order))
    for ax, (title, values) in zip(axes, panels, strict=True):
        v = np.array([np.nan if x is None else x for x in values], dtype=float)
        ax.barh(y, np.nan_to_num(v), color=np.where(v >= 0, "C3", "C0"), height=0.6)
        ax.axvline(0, color="k", lw=0.8)
        ax.set_title(title, fontsize=10)
        ax.grid(axis="x", alpha=0.3)
    axes[0].set_yticks(y, labels, fontsize=8)
    fig.suptitle("Sensitivity: each unknown from the low to the high end of its range "
                 "(one at a time, shared draws)", fontsize=10)  # fmt: skip
    fig.tight_layout()
    fig.savefig(path)
    plt.close(fig)


def _nan(value: float | None) -> float:
    """A number to plot (NaN, a gap, for what was not measured)."""
    return float("nan") if value is None else value
