"""Compare runs (R'_Fz against Eq. 9 and Table 5) and sweep a scenario over a parameter grid."""

from __future__ import annotations

import csv
import itertools
import json
import math
from collections.abc import Callable
from dataclasses import dataclass
from pathlib import Path
from typing import Any

import numpy as np

from screwbench.errors import ConfigError

# Table 5 of the paper (v_a = 1 mm/s, mean F_z over 22-28 mm, 10 repeats): R'_Fz in %.
PAPER_TABLE5 = {0.6: 83.6, 1.0: 73.7, 1.5: 61.7, 2.0: 50.4}


@dataclass(frozen=True)
class RunRecord:
    """One run folder as compare sees it."""

    path: Path
    summary: dict[str, Any]

    @property
    def strategy(self) -> str:
        return self.summary["scenario"]["controller"]["strategy"]

    @property
    def r_over_h(self) -> float:
        c = self.summary["scenario"]["controller"]
        return 0.0 if c["strategy"] == "linear" else float(c["r_over_h"])

    @property
    def speed(self) -> float:
        return float(self.summary["scenario"]["controller"]["insertion_speed_mm_s"])


def load_run(path: Path) -> RunRecord:
    """Read a run folder (its summary.json).

    Raises:
        ConfigError: not a run folder.
    """
    summary_path = Path(path) / "summary.json"
    if not summary_path.is_file():
        raise ConfigError(str(path), "not a run folder (no summary.json)")
    return RunRecord(Path(path), json.loads(summary_path.read_text()))


def theory_ratio(r_over_h: float) -> float:
    """R_Fz of Eq. 7 and 9: axial force with screw / linear = 1 / sqrt(1 + (r/h)^2)."""
    return 1.0 / math.sqrt(1.0 + r_over_h**2)


def experiment_of(runs: list[RunRecord]) -> str:
    """The one experiment the runs share ("clearance", "interference" or "point_contact")."""
    kinds = {r.summary["scenario"].get("experiment", "clearance") for r in runs}
    if len(kinds) != 1:
        raise ConfigError("compare", f"runs of different experiments: {sorted(kinds)}")
    return kinds.pop()


# Per-experiment comparison columns: (row key, summary key) averaged over repeats.
EXPERIMENT_COLUMNS = {
    "point_contact": ["k_measured", "mu_a", "mu_a_theory", "mu_t", "mu_t_theory", "normal_n"],
    "interference": [
        "fa_n",
        "fa_theory_n",
        "mt_nm",
        "mt_theory_nm",
        "h_w_mm",
        "h_w_theory_mm",
    ],
}


def _experiment_rows(runs: list[RunRecord], kind: str) -> list[dict[str, Any]]:
    """Point-contact or interference runs grouped by (strategy, r/h): their summary numbers,
    k'/k (point contact) or R_h = h'_W / h_W (interference) in %."""
    groups: dict[float, list[RunRecord]] = {}
    for run in runs:
        groups.setdefault(run.r_over_h, []).append(run)
    rows = []
    for k, members in sorted(groups.items()):
        row: dict[str, Any] = {
            "strategy": "linear" if k == 0 else "screw",
            "r_over_h": k,
            "runs": len(members),
            "statuses": sorted({m.summary["status"] for m in members}),
        }
        for key in EXPERIMENT_COLUMNS[kind]:
            row[key] = _mean(m.summary.get(key) for m in members)
        if kind == "point_contact":
            row["k_ratio_pct"] = 100 * row["k_measured"] / k if k and row["k_measured"] else None
        elif row["h_w_theory_mm"]:
            row["rh_pct"] = 100 * row["h_w_mm"] / row["h_w_theory_mm"]
        else:
            row["rh_pct"] = None
        rows.append(row)
    return rows


def comparison_rows(runs: list[RunRecord]) -> list[dict[str, Any]]:
    """One row per (strategy, r/h, speed): mean F_z, R'_Fz, theory, difference, paper.

    Point-contact and interference runs get their own columns (`_experiment_rows`).

    The linear baseline of a row is the mean F_z of the linear runs at the same speed.
    Repeats (runs that differ only in seed) are averaged; their spread is reported.
    """
    kind = experiment_of(runs)
    if kind != "clearance":
        return _experiment_rows(runs, kind)
    groups: dict[tuple[float, float], list[RunRecord]] = {}
    for run in runs:
        groups.setdefault((run.speed, run.r_over_h), []).append(run)
    rows = []
    for (speed, k), members in sorted(groups.items()):
        fz = [m.summary["mean_fz_window_n"] for m in members]
        fz_ok = [f for f in fz if f is not None]
        base = groups.get((speed, 0.0), [])
        base_fz = [
            m.summary["mean_fz_window_n"] for m in base if m.summary["mean_fz_window_n"] is not None
        ]
        ratio = ratios = None
        if fz_ok and base_fz and np.mean(base_fz) != 0:
            ratios = np.array(fz_ok) / np.mean(base_fz)
            ratio = float(np.mean(ratios))
        theory = theory_ratio(k)
        paper = PAPER_TABLE5.get(k) if speed == 1.0 else None
        rows.append(
            {
                "strategy": "linear" if k == 0 else "screw",
                "r_over_h": k,
                "insertion_speed_mm_s": speed,
                "runs": len(members),
                "statuses": sorted({m.summary["status"] for m in members}),
                "mean_fz_window_n": float(np.mean(fz_ok)) if fz_ok else None,
                "ratio_pct": None if ratio is None else 100 * ratio,
                "ratio_std_pct": None
                if ratios is None or len(ratios) < 2
                else 100 * float(np.std(ratios, ddof=1)),
                "theory_pct": 100 * theory,
                "diff_pp": None if ratio is None else 100 * (ratio - theory),
                "paper_pct": 100.0 if k == 0 and speed == 1.0 else paper,
                "mean_abs_fx_window_n": _mean(m.summary["mean_abs_fx_window_n"] for m in members),
                "mean_abs_fy_window_n": _mean(m.summary["mean_abs_fy_window_n"] for m in members),
            }
        )
    return rows


def _mean(values) -> float | None:
    values = [v for v in values if v is not None]
    return float(np.mean(values)) if values else None


def format_table(rows: list[dict[str, Any]]) -> str:
    """The comparison as a fixed-width text table."""
    if rows and "mean_fz_window_n" not in rows[0]:
        keys = ["strategy", "r_over_h", "runs"] + [
            k for k in rows[0] if k not in ("strategy", "r_over_h", "runs", "statuses")
        ]
        width = {k: max(len(k), 9) for k in keys}
        lines = [" ".join(f"{k:>{width[k]}}" for k in keys)]
        lines.append("-" * len(lines[0]))
        for r in rows:
            cells = []
            for k in keys:
                v = r[k]
                text = "-" if v is None else (f"{v:.4g}" if isinstance(v, float) else str(v))
                cells.append(f"{text:>{width[k]}}")
            lines.append(" ".join(cells))
        return "\n".join(lines)
    head = (
        f"{'strategy':<8} {'r/h':>5} {'v_a':>5} {'runs':>4} {'mean Fz (N)':>12} "
        f"{'R_Fz sim %':>11} {'std':>5} {'theory %':>9} {'diff pp':>8} {'paper %':>8}"
    )
    lines = [head, "-" * len(head)]
    for r in rows:

        def fmt(v, spec):
            return format(v, spec) if v is not None else "-"

        lines.append(
            f"{r['strategy']:<8} {r['r_over_h']:>5g} {r['insertion_speed_mm_s']:>5g} "
            f"{r['runs']:>4} {fmt(r['mean_fz_window_n'], '12.3f')} "
            f"{fmt(r['ratio_pct'], '11.1f')} {fmt(r.get('ratio_std_pct'), '5.1f')} "
            f"{r['theory_pct']:>9.1f} "
            f"{fmt(r['diff_pp'], '8.1f')} {fmt(r['paper_pct'], '8.1f')}"
        )
    return "\n".join(lines)


def write_comparison(runs: list[RunRecord], out_dir: Path) -> list[dict[str, Any]]:
    """comparison.json, comparison.csv and an F_z-vs-depth overlay (fz_overlay.png)."""
    from screwbench.recorder import plot_fz_vs_depth

    out_dir.mkdir(parents=True, exist_ok=True)
    rows = comparison_rows(runs)
    (out_dir / "comparison.json").write_text(json.dumps(rows, indent=2) + "\n")
    with open(out_dir / "comparison.csv", "w", newline="") as fh:
        writer = csv.DictWriter(fh, fieldnames=list(rows[0]))
        writer.writeheader()
        for r in rows:
            writer.writerow({k: (";".join(v) if isinstance(v, list) else v) for k, v in r.items()})
    if experiment_of(runs) == "point_contact":  # slides, not insertions: no F_z-depth overlay
        return rows
    curves = []
    for run in runs:
        table = np.loadtxt(run.path / "timeseries.csv", delimiter=",", skiprows=1, ndmin=2)
        label = run.path.name
        curves.append((label, table, run.summary))
    plot_fz_vs_depth(curves, out_dir / "fz_overlay.png", title="F_z against depth, all runs")
    return rows


def parse_grid(params: list[str]) -> dict[str, list[Any]]:
    """`key.path=v1,v2,...` strings -> {key.path: [values]} (values parsed as YAML)."""
    import yaml

    grid: dict[str, list[Any]] = {}
    for item in params:
        if "=" not in item:
            raise ConfigError("--param", f"expected key.path=v1,v2,..., got {item!r}")
        key, values = item.split("=", 1)
        grid[key.strip()] = [yaml.safe_load(v) for v in _split_top_level(values) if v.strip()]
        if not grid[key.strip()]:
            raise ConfigError(key.strip(), "no values given")
    return grid


def _split_top_level(text: str) -> list[str]:
    """Split on commas outside brackets: "0,[0,2],1" -> ["0", "[0,2]", "1"]."""
    parts, depth, start = [], 0, 0
    for i, ch in enumerate(text):
        depth += ch in "[{"
        depth -= ch in "]}"
        if ch == "," and depth == 0:
            parts.append(text[start:i])
            start = i + 1
    parts.append(text[start:])
    return parts


def grid_overrides(grid: dict[str, list[Any]], repeats: int) -> list[tuple[str, list[str]]]:
    """(run name, overrides) for every grid point and repeat. r/h = 0 means linear."""
    runs = []
    keys = list(grid)
    for values in itertools.product(*(grid[k] for k in keys)):
        for rep in range(repeats):
            overrides = [f"{k}={v}" for k, v in zip(keys, values, strict=True)]
            point = dict(zip(keys, values, strict=True))
            if point.get("controller.r_over_h") == 0:  # 0 or 0.0 as written
                overrides = [o for o in overrides if not o.startswith("controller.r_over_h=")]
                overrides.append("controller.strategy=linear")
            elif "controller.r_over_h" in point:
                overrides.append("controller.strategy=screw")
            overrides.append(f"run.seed={rep}")
            name = "_".join(f"{k.split('.')[-1]}={_slug(v)}" for k, v in point.items())
            name += f"_rep{rep}"
            runs.append((name, overrides))
    return runs


def _slug(value: Any) -> str:
    """A grid value as a folder-name fragment."""
    if isinstance(value, (list, tuple)):
        return "-".join(str(v) for v in value)
    return str(value)


def sweep(
    scenario_path: Path,
    grid: dict[str, list[Any]],
    out_dir: Path,
    repeats: int = 1,
    workers: int | None = None,
    rerun: bool = False,
    progress: Callable[[str, str], None] | None = None,
    scheduler: str | None = None,
    dask_local: int | None = None,
) -> list[dict[str, Any]]:
    """Run the grid in parallel; write runs/, results.* and the comparison into `out_dir`.

    `scheduler` / `dask_local` run it on a Dask cluster instead of the local process pool; a
    rerun of the same command skips the runs already finished (`screwbench.sweeps`).
    """
    from screwbench.scenario import load_scenario
    from screwbench.sweeps import Job, run_jobs

    runs = grid_overrides(grid, repeats)
    for _, overrides in runs:  # validate every grid point before starting any
        load_scenario(scenario_path, overrides)
    jobs = [Job(name, tuple(ov)) for name, ov in runs]
    rows = run_jobs(
        scenario_path,
        jobs,
        out_dir,
        workers=workers,
        scheduler=scheduler,
        dask_local=dask_local,
        rerun=rerun,
        progress=None if progress is None else lambda r: progress(r["name"], r["status"]),
    )
    records = [load_run(out_dir / "runs" / r["name"]) for r in rows if r["status"] != "failed"]
    return write_comparison(records, out_dir)
