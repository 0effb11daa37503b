"""The clearance fit of Section V.C (Table 5, Fig. 19-20): the Eq. 41 loop inserts the peg into
a rigid bore; the result is the mean F_z over the depth window, and across runs
R'_Fz = F_z(screw) / F_z(linear) beside Eq. 9's 1 / sqrt(1 + (r/h)^2) and the paper's Table 5.

The screw's pitch refers to the peg's own radius (the surface that slides on the bore).
"""

from __future__ import annotations

import re
from collections.abc import Sequence
from pathlib import Path

import numpy as np

from screwbench import paper, theory
from screwbench.control import REFERENCE, Screw, is_reference, key_label
from screwbench.control.strategies import StrategyKey
from screwbench.experiments import insertion_setup
from screwbench.experiments.base import (
    ComparisonRow,
    Experiment,
    Progress,
    fz_ratio,
    insertion_summary,
    key_r_over_h,
    mean_of,
    number,
    paired_by_seed,
    run_speed,
    run_strategy,
    strategy_order,
)
from screwbench.experiments.insertion_setup import run_insertion_scenario
from screwbench.json_types import JsonValue, as_float
from screwbench.outputs.plots import (
    RatioFigure,
    RatioSeries,
    curve_label,
    plot_fz_vs_depth,
    plot_ratio_vs_r_over_h,
    run_label,
    scenario_value,
    setting_differences,
)
from screwbench.outputs.timeseries import read_table
from screwbench.scenario.model import Scenario
from screwbench.sim.result import RunResult
from screwbench.sim.summary import InsertionSummary, RunSummary

RATIO = "R'_Fz %"


class Clearance(Experiment):
    """Section V.C: insertion into a rigid bore with clearance (module docstring)."""

    name = "clearance"

    def run(self, scenario: Scenario, progress: Progress | None = None) -> RunResult:
        return run_insertion_scenario(scenario, progress, screw_radius_m=screw_radius_m(scenario))

    def preflight(self, scenario: Scenario) -> None:
        insertion_setup.preflight(scenario, screw_radius_m(scenario))

    def validity(self, result: RunResult) -> tuple[list[str], list[str]]:
        clearance_m = result.cell.config.radial_clearance_m
        return insertion_setup.validity(result, radial_clearance_m=clearance_m)

    def figures(self, result: RunResult, folder: Path) -> list[str]:
        plot_fz_vs_depth(
            [(run_label(result.summary), result.table, result.summary)], folder / "fz_vs_depth.png"
        )
        return ["fz_vs_depth.png"]

    def result_line(self, scenario: Scenario, summary: RunSummary) -> str:
        lo, hi = scenario.run.window_mm
        s = insertion_summary(summary)
        return (
            f"depth {number(s.depth_reached_mm, '.2f')} mm, mean F_z in {lo:g}-{hi:g} mm = "
            f"{number(s.mean_fz_window_n, '.3f')} N, "
            f"{number(s.realtime_factor, '.1f')}x realtime"
        )

    def comparison_rows(self, summaries: Sequence[RunSummary]) -> list[ComparisonRow]:
        """One row per (speed, strategy with its parameters): mean F_z, R'_Fz, theory,
        difference, paper.

        The baseline of a row is the mean F_z of the reference strategy's runs (linear
        insertion) at the same speed. Repeats (runs that differ only in seed) are averaged;
        their spread is reported. A run outside the model's validity (`valid` false) or
        without window means never enters a ratio; a row without a ratio says why in `note`
        ("n/a (no contact in the window ...)").
        """
        groups: dict[tuple[float, StrategyKey], list[InsertionSummary]] = {}
        for s in summaries:
            groups.setdefault((run_speed(s), run_strategy(s)), []).append(insertion_summary(s))
        rows = []
        for (speed, key), members in sorted(
            groups.items(), key=lambda kv: (kv[0][0], strategy_order(kv[0][1]))
        ):
            reference = [m for (v, k), g in groups.items() if v == speed and is_reference(k)
                         for m in g]  # fmt: skip
            fz_ok, why = _usable_fz(members)
            base_fz, base_why = _usable_fz(reference)
            ratio = ratios = None
            note = ""
            if fz_ok and base_fz and np.mean(base_fz) != 0:
                ratio = float(np.mean(fz_ok) / np.mean(base_fz))
                # The spread: each repeat's own screw / linear ratio (a repeat's runs share its
                # draw of the fixture error and the sensor bias).
                pairs = paired_by_seed(members, reference)
                ratios = np.array([fz_ratio(lin, s) for lin, s in pairs])
                if len(ratios) < 2:
                    ratios = np.array(fz_ok) / np.mean(base_fz)
                if why:
                    note = f"{len(members) - len(fz_ok)} of {len(members)} runs left out ({why})"
            else:
                note = f"n/a ({why or base_why or 'no linear run at this speed'})"
            rows.append(_ratio_row(speed, key, members, fz_ok, ratio, ratios) | {"note": note})
        return rows

    def format_comparison(self, rows: list[ComparisonRow]) -> str:
        """The comparison as a table in the docs' names and units (R'_Fz, v_a in mm/s), each
        column aligned whether a row has its number or not ("-")."""
        head = (
            f"{'strategy':<8} {'r/h':>5} {'v_a mm/s':>8} {'runs':>4} {'mean F_z N':>11} "
            f"{RATIO:>8} {'std pp':>6} {'Eq. 9 %':>8} {'diff pp':>8} {'paper %':>8}  note"
        )
        lines = [head, "-" * len(head)]
        for r in rows:
            lines.append(
                f"{r['strategy']:<8} {r['r_over_h']:>5g} {r['insertion_speed_mm_s']:>8g} "
                f"{r['runs']:>4} {_fmt(r['mean_fz_window_n'], '11.3f')} "
                f"{_fmt(r['ratio_pct'], '8.1f')} {_fmt(r.get('ratio_std_pct'), '6.1f')} "
                f"{_num(r['theory_pct']):>8.1f} "
                f"{_fmt(r['diff_pp'], '+8.1f')} {_fmt(r['paper_pct'], '8.1f')}  {r.get('note', '')}"
            )
        return "\n".join(lines)

    def comparison_figures(self, runs: list[tuple[Path, RunSummary]], folder: Path) -> list[str]:
        """fz_overlay.png (every run's F_z against depth from just before contact, each grid
        point's R'_Fz in the legend) and, where a twisting strategy has a ratio,
        ratio_vs_r_over_h.png (`ratio_figure`)."""
        groups = self.setting_groups([s for _, s in runs])
        written = []
        figure = ratio_figure(groups)
        if figure.series:
            plot_ratio_vs_r_over_h(figure, folder / RATIO_FIGURE)
            written.append(RATIO_FIGURE)
        ordered = sorted(runs, key=lambda r: (run_speed(r[1]), strategy_order(run_strategy(r[1]))))
        curves = [  # the legend in the table's order: linear first, then by r/h
            (run_label(s).rsplit(" (", 1)[0], read_table(path / "timeseries.csv"), s)
            for path, s in ordered
            if (path / "timeseries.csv").is_file()  # (left out of the run folders: no figure)
        ]
        if not curves:
            return written
        ratios = None
        if len(groups) == 1:  # one setting: each label is one grid point's ratio
            ratios = {
                curve_label(str(r["label"]), _num(r["insertion_speed_mm_s"])): _optional(
                    r["ratio_pct"]
                )
                for r in groups[0][1]
            }
        plot_fz_vs_depth(
            curves,
            folder / "fz_overlay.png",
            title="F_z against depth, all runs",
            ratios_pct=ratios,
            zoom_to_contact=True,
        )
        return ["fz_overlay.png", *written]

    def setting_groups(
        self, summaries: Sequence[RunSummary]
    ) -> list[tuple[str, list[ComparisonRow]]]:
        """The comparison rows per setting: runs that differ beyond their strategy, speed and
        seed (`outputs.plots.setting_differences`, a grid's other axes) get rows of their own,
        labelled "cell.friction 0.1"; one setting has the label ""."""
        differ = list(setting_differences(summaries))
        by: dict[str, list[RunSummary]] = {}
        for s in summaries:
            flat = {k: scenario_value(s, k) for k in differ}
            by.setdefault(", ".join(f"{k} {v}" for k, v in flat.items()), []).append(s)
        return [(label, self.comparison_rows(members)) for label, members in by.items()]


RATIO_FIGURE = "ratio_vs_r_over_h.png"


def ratio_figure(groups: list[tuple[str, list[ComparisonRow]]]) -> RatioFigure:
    """What the R'_Fz-against-r/h figure plots, from comparison rows per setting
    (`Clearance.setting_groups`): one series per twisting strategy, speed and setting, from its
    linear reference's 100 % at r/h 0 through each r/h that has a ratio (its band: +-1 sd of
    the repeats' paired ratios where there are several); Eq. 9's curve over the range; the
    paper's Table 5 points where the rows carry them (linear and screw at its 1 mm/s)."""
    series: list[RatioSeries] = []
    paper_points: dict[float, float] = {}
    top = 2.0
    for group, rows in groups:
        lines: dict[tuple[str, float], list[ComparisonRow]] = {}
        for r in rows:
            if r["strategy"] != REFERENCE and r["ratio_pct"] is not None:
                lines.setdefault((str(r["strategy"]), _num(r["insertion_speed_mm_s"])), []).append(
                    r
                )
            paper = _optional(r["paper_pct"])
            if paper is not None and _num(r["r_over_h"]) > 0:
                paper_points[_num(r["r_over_h"])] = paper
        for (strategy, speed), members in lines.items():
            members = sorted(members, key=lambda r: _num(r["r_over_h"]))
            reference = [r for r in rows if r["strategy"] == REFERENCE
                         and r["insertion_speed_mm_s"] == speed]  # fmt: skip
            points: list[tuple[float, float, tuple[float, float] | None, int]] = []
            if reference:
                points.append((0.0, 100.0, None, int(_num(reference[0]["runs_used"]))))
            for r in members:
                std, ratio = _optional(r.get("ratio_std_pct")), _num(r["ratio_pct"])
                band = None if std is None else (ratio - std, ratio + std)
                points.append((_num(r["r_over_h"]), ratio, band, int(_num(r["runs_used"]))))
            top = max(top, points[-1][0])
            label = curve_label(strategy, speed) + (f", {group}" if group else "")
            series.append(
                RatioSeries(
                    label,
                    tuple(p[0] for p in points),
                    tuple(p[1] for p in points),
                    tuple(p[2] for p in points),
                    tuple(p[3] for p in points),
                )
            )
    grid = np.linspace(0.0, top, 200)
    theory_pct = np.array([100 * theory.axial_force_ratio(k) for k in grid])
    return RatioFigure(
        series=tuple(series),
        theory=(grid, theory_pct),
        paper=tuple(sorted(paper_points.items())),
        title="axial force with the twist, relative to linear insertion",
    )


def screw_radius_m(scenario: Scenario) -> float:
    """The r of the twist's pitch h = r / (r/h): the peg's own radius (it slides on the bore), as
    the run builds it (drawn per seed with `cell.fit`)."""
    return 0.5 * scenario.diameters_m()[1]


def _ratio_row(
    speed: float,
    key: StrategyKey,
    members: list[InsertionSummary],
    fz_ok: list[float],
    ratio: float | None,
    ratios: np.ndarray | None,
) -> ComparisonRow:
    k = key_r_over_h(key)
    theory_ratio = theory.axial_force_ratio(k)
    at_paper_speed = speed == paper.TABLE5_SPEED_MM_S
    paper_pct = None
    if at_paper_speed and key[0] in (REFERENCE, Screw.name) and _papers_part(members):
        paper_pct = 100.0 if is_reference(key) else paper.TABLE5.get(k)
    return {
        "strategy": str(key[0]),
        "r_over_h": k,
        "label": key_label(key),
        "insertion_speed_mm_s": speed,
        "runs": len(members),
        "runs_used": len(fz_ok),
        "statuses": list(sorted({m.status for m in members})),
        "mean_fz_window_n": float(np.mean(fz_ok)) if fz_ok else None,
        "ratio_pct": None if ratio is None else 100 * ratio,
        "ratio_std_pct": None
        if ratios is None or len(ratios) < 2
        else 100 * float(np.std(ratios, ddof=1)),
        "theory_pct": 100 * theory_ratio,
        "diff_pp": None if ratio is None else 100 * (ratio - theory_ratio),
        "paper_pct": paper_pct,
        "mean_abs_fx_window_n": mean_of(m.mean_abs_fx_window_n for m in members),
        "mean_abs_fy_window_n": mean_of(m.mean_abs_fy_window_n for m in members),
    }


# Table 5's part (Section V.C): the aluminium peg and hole, mm. The paper's R' is a
# measurement of that part; another part's rows get none.
PAPER_PART_MM = {"peg_diameter_mm": 29.96, "hole_diameter_mm": 30.0}


def _papers_part(members: list[InsertionSummary]) -> bool:
    """Whether the runs are of the paper's peg and hole (`PAPER_PART_MM`): the diameters each
    run built (drawn with `cell.fit`: then never the paper's part; older summaries without
    them: the scenario's)."""

    def built(m: InsertionSummary) -> tuple[JsonValue, JsonValue, JsonValue]:
        cell = m.scenario.get("cell", {})
        cell = cell if isinstance(cell, dict) else {}
        peg = cell.get("peg_diameter_mm") if m.peg_diameter_mm is None else m.peg_diameter_mm
        hole = cell.get("hole_diameter_mm") if m.hole_diameter_mm is None else m.hole_diameter_mm
        return cell.get("fit"), peg, hole

    part = (None, PAPER_PART_MM["peg_diameter_mm"], PAPER_PART_MM["hole_diameter_mm"])
    return all(built(m) == part for m in members)


def _usable_fz(members: list[InsertionSummary]) -> tuple[list[float], str]:
    """The window F_z of the runs that may enter a ratio, and why the others may not."""
    usable: list[float] = []
    reasons: list[str] = []
    for m in members:
        if not m.is_valid:
            reasons += m.invalid_reasons or ["not valid"]
        elif m.mean_fz_window_n is None:
            reasons.append("never reached the window")
        else:
            usable.append(m.mean_fz_window_n)
    return usable, _grouped(reasons)


def _grouped(reasons: list[str]) -> str:
    """The reasons, one per kind (the same words with other numbers), each with how many runs
    it stands for: a note stays short however many repeats a row has."""
    kinds: dict[str, list[str]] = {}
    for reason in reasons:
        kinds.setdefault(re.sub(r"[-+]?\d[\d.e+-]*", "#", reason), []).append(reason)
    return "; ".join(
        group[0] if len(group) == 1 else f"{len(group)} runs: {group[0]}, ..."
        for group in kinds.values()
    )


def _fmt(value: JsonValue, spec: str) -> str:
    """`value` in `spec` ("11.3f"), or "-" right-aligned to the same width."""
    width = int("".join(c for c in spec.split(".")[0] if c.isdigit()) or 0)
    return format(value, spec) if value is not None else "-".rjust(width)


def _num(value: JsonValue) -> float:
    """A number of a comparison row."""
    return as_float(value, "comparison row")


def _optional(value: JsonValue) -> float | None:
    return None if value is None else _num(value)
