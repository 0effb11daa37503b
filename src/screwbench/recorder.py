"""Write a run's outputs: summary.json, timeseries.csv, fz_vs_depth.png (point contact:
wrench_vs_time.png) and run.rrd.

Everything is first written into a temporary folder beside the target and moved into place at
the end, so an interrupted or failed run leaves no half-written output folder.
"""

from __future__ import annotations

import json
import shutil
import tempfile
from pathlib import Path

import matplotlib

matplotlib.use("Agg")  # headless
import matplotlib.pyplot as plt  # noqa: E402
import numpy as np  # noqa: E402

from screwbench.simulation import COLUMNS, RunResult  # noqa: E402


def write_run(result: RunResult, out_dir: Path, rerun: bool = True) -> Path:
    """Write all outputs of `result` into `out_dir` (created; replaced if it exists)."""
    out_dir = Path(out_dir)
    out_dir.parent.mkdir(parents=True, exist_ok=True)
    staging = Path(tempfile.mkdtemp(prefix=f".{out_dir.name}.", dir=out_dir.parent))
    try:
        (staging / "summary.json").write_text(json.dumps(result.summary, indent=2) + "\n")
        write_table(result.table, staging / "timeseries.csv")
        if result.scenario.experiment == "point_contact":
            plot_wrench_vs_time(result, staging / "wrench_vs_time.png")
        else:
            plot_fz_vs_depth([result], staging / "fz_vs_depth.png")
        if rerun:
            from screwbench.rerun_log import write_recording

            write_recording(result, staging / "run.rrd")
        if out_dir.exists():
            shutil.rmtree(out_dir)
        staging.rename(out_dir)
    except BaseException:
        shutil.rmtree(staging, ignore_errors=True)
        raise
    return out_dir


def write_table(table: np.ndarray, path: Path) -> None:
    """The time series as CSV (fixed 10-digit format: identical runs give identical files)."""
    np.savetxt(path, table, delimiter=",", header=",".join(COLUMNS), comments="", fmt="%.10g")


def plot_fz_vs_depth(
    results: list[RunResult] | list[tuple[str, np.ndarray, dict]],
    path: Path,
    title: str | None = None,
) -> None:
    """F_z against depth of one or more runs, the summary window shaded."""
    fig, ax = plt.subplots(figsize=(8, 4.5), dpi=110)
    window = None
    for item in results:
        if isinstance(item, RunResult):
            label, table, summary = _label(item.summary), item.table, item.summary
        else:
            label, table, summary = item
        ax.plot(table[:, 1], table[:, 10], lw=0.8, label=label)
        window = summary["scenario"]["run"]["window_mm"]
    if window:
        ax.axvspan(*window, color="0.9", zorder=0, label=f"window {window[0]:g}-{window[1]:g} mm")
    ax.set_xlabel("depth below the chamfer (mm)")
    ax.set_ylabel("F_z on the peg (N)")
    ax.set_xlim(left=-2)
    ax.grid(alpha=0.3)
    ax.legend(fontsize=8)
    ax.set_title(title or "axial force against depth")
    fig.tight_layout()
    fig.savefig(path)
    plt.close(fig)


def plot_wrench_vs_time(result: RunResult, path: Path) -> None:
    """The point-contact bench's forces and M_z against time, the stages marked (Fig. 13)."""
    t, s = result.table[:, 0], result.summary
    pc = result.scenario.point_contact
    stage_s = pc.stage_mm / result.scenario.controller.insertion_speed_mm_s
    fig, (ax, ax_m) = plt.subplots(2, 1, figsize=(8, 5.5), dpi=110, sharex=True)
    for col, name in ((8, "F_x"), (9, "F_y"), (10, "F_z")):
        ax.plot(t, result.table[:, col], lw=0.8, label=name)
    ax_m.plot(t, result.table[:, 13], lw=0.8, color="C3", label="M_z")
    for a in (ax, ax_m):
        a.axvspan(pc.settle_s, pc.settle_s + stage_s, color="0.93", zorder=0)
        a.grid(alpha=0.3)
        a.legend(fontsize=8, loc="upper right")
    ax.set_ylabel("force on the peg (N)")
    ax_m.set_ylabel("moment (N m)")
    ax_m.set_xlabel("time (s); shaded: linear stage, then screw stage")
    k = s.get("k_measured")
    ax.set_title(
        f"point contact, r/h = {s['k']:g}: k' = {k:.3f}" if k is not None else "point contact"
    )
    fig.tight_layout()
    fig.savefig(path)
    plt.close(fig)


def _label(summary: dict) -> str:
    c = summary["scenario"]["controller"]
    name = "linear" if c["strategy"] == "linear" else f"screw r/h = {c['r_over_h']:g}"
    return f"{name}, v_a {c['insertion_speed_mm_s']:g} mm/s ({summary['status']})"
