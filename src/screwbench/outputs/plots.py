"""Plotting primitives shared by the experiments' figures (headless matplotlib): F_z against
depth (`plot_fz_vs_depth`), R'_Fz against r/h (`plot_ratio_vs_r_over_h`), and what runs differ
in beyond their strategy (`setting_differences`: which runs may share one ratio)."""

from __future__ import annotations

import json
from collections.abc import Sequence
from dataclasses import dataclass
from pathlib import Path

import matplotlib

matplotlib.use("Agg")  # headless
import matplotlib.pyplot as plt  # noqa: E402
import numpy as np  # noqa: E402

from screwbench.control import STRATEGIES, key_label, strategy_key  # noqa: E402
from screwbench.json_types import JsonObject, JsonValue, as_float, as_object  # noqa: E402
from screwbench.sim.result import DEPTH, FZ  # noqa: E402
from screwbench.sim.summary import RunSummary  # noqa: E402

Curve = tuple[str, np.ndarray, RunSummary]  # (label, table, summary)

# What a run's strategy is, as its resolved scenario records it: runs that differ only in these
# (and in their name and seed) are runs of one setting, whose forces may be divided.
_STRATEGY_KEYS = {"strategy", "screw", "insertion_speed_mm_s"} | {
    p for name in STRATEGIES.names() for p in STRATEGIES.get(name).parameters
}


def curve_label(strategy_label: str, speed_mm_s: float) -> str:
    """ "screw r/h 1, v_a 1 mm/s": a grid point's strategy and speed, for legends."""
    return f"{strategy_label}, v_a {speed_mm_s:g} mm/s"


def run_label(summary: RunSummary) -> str:
    """ "linear" or "screw r/h = k", speed and status of a run, for legends."""
    c = as_object(summary.scenario["controller"], "scenario.controller")
    speed = as_float(c["insertion_speed_mm_s"], "insertion_speed_mm_s")
    label = curve_label(key_label(strategy_key(c)), speed)
    return f"{label} ({summary.status})"


def scenario_value(summary: RunSummary, key: str) -> JsonValue:
    """The resolved value of a dotted scenario key ("controller.admittance_step_mm") of a run."""
    return tree_value(summary.scenario, key)


def tree_value(tree: JsonObject, key: str) -> JsonValue:
    """The value of a dotted key ("controller.admittance_step_mm") of a resolved scenario's
    tree (None where it has none)."""
    node: JsonValue = tree
    for part in key.split("."):
        node = node.get(part) if isinstance(node, dict) else None
    return node


def setting_differences(summaries: Sequence[RunSummary]) -> dict[str, list[JsonValue]]:
    """The scenario keys ("cell.friction") whose values differ between the runs, with the
    values, leaving out what makes a run's strategy (the strategy, its parameters, the speed)
    and its identity (name, `run.seed`): empty when the runs are of one cell and setting."""
    flat = [_flatten(s.scenario) for s in summaries]
    keys = sorted({k for f in flat for k in f})
    out: dict[str, list[JsonValue]] = {}
    for key in keys:
        if key in ("name", "run.seed") or (
            key.startswith("controller.") and key.split(".", 1)[1] in _STRATEGY_KEYS
        ):
            continue
        values = list(dict.fromkeys(json.dumps(f.get(key)) for f in flat))
        if len(values) > 1:
            out[key] = [json.loads(v) for v in values]
    return out


def _flatten(tree: JsonObject, prefix: str = "") -> JsonObject:
    out: JsonObject = {}
    for k, v in tree.items():
        if isinstance(v, dict):
            out |= _flatten(v, f"{prefix}{k}.")
        else:
            out[f"{prefix}{k}"] = v
    return out


def contact_onset_mm(table: np.ndarray, threshold_n: float = 1.0, hold_mm: float = 0.5) -> float:
    """The depth from which |F_z| stays above `threshold_n` for `hold_mm` of travel (90 % of
    its samples): where the peg starts to push on the bore. A chamfer's momentary spike does
    not count. The run's last depth when it never does."""
    depth, fz = table[:, DEPTH], np.abs(table[:, FZ])
    reach = np.maximum.accumulate(depth)
    above = fz > threshold_n
    for i in np.flatnonzero(above):
        j = int(np.searchsorted(reach, depth[i] + hold_mm))
        if j < len(depth) and above[i:j].mean() >= 0.9:
            return float(depth[i])
    return float(depth[-1])


def plot_fz_vs_depth(
    curves: list[Curve],
    path: Path,
    title: str | None = None,
    *,
    ratios_pct: dict[str, float | None] | None = None,
    zoom_to_contact: bool = False,
) -> None:
    """F_z against depth of one or more runs, the summary window shaded.

    Curves with the same label (repeats of one grid point) share a colour and one legend entry.
    `ratios_pct`: R'_Fz per label, shown in the legend. `zoom_to_contact`: the x axis starts
    2 mm before the first contact (`contact_onset_mm`), the free-space approach before it left
    out and said so.
    """
    fig, ax = plt.subplots(figsize=(8, 4.5), dpi=110)
    window = None
    labels = list(dict.fromkeys(label for label, _, _ in curves))
    cmap = plt.get_cmap("tab10" if len(labels) <= 10 else "tab20")
    colours = {label: cmap(i % cmap.N) for i, label in enumerate(labels)}
    drawn: set[str] = set()
    for label, table, summary in curves:
        first = label not in drawn
        drawn.add(label)
        ratio = (ratios_pct or {}).get(label)
        shown = label if ratio is None else f"{label}: R'_Fz {ratio:.1f} %"
        ax.plot(
            table[:, DEPTH],
            table[:, FZ],
            lw=0.8,
            color=colours[label],
            alpha=1.0 if first else 0.5,
            label=shown if first else None,
        )
        run = as_object(summary.scenario["run"], "scenario.run")
        window = [as_float(v, "run.window_mm") for v in _list(run["window_mm"])]
    if window:
        ax.axvspan(*window, color="0.9", zorder=0, label=f"window {window[0]:g}-{window[1]:g} mm")
    left = -2.0
    if zoom_to_contact and curves:
        onset = min(contact_onset_mm(table) for _, table, _ in curves)
        if onset - 2.0 > left + 2.0:  # worth leaving out
            left = onset - 2.0
            ax.text(0.01, 0.02, f"before {onset:.1f} mm: no contact yet (F_z ~ 0), not shown",
                    transform=ax.transAxes, fontsize=7, color="0.4")  # fmt: skip
    ax.set_xlabel("depth below the chamfer (mm)")
    ax.set_ylabel("F_z on the peg (N)")
    ax.set_xlim(left=left)
    ax.grid(alpha=0.3)
    ax.legend(fontsize=8, ncol=1 + len(labels) // 8)
    ax.set_title(title or "axial force against depth")
    fig.tight_layout()
    fig.savefig(path)
    plt.close(fig)


@dataclass(frozen=True)
class RatioSeries:
    """One line of the R'_Fz figure: a twisting strategy at one speed (and grid point of the
    other axes), its linear reference at r/h 0 (100 %) first; `band_pct` is (low, high) per
    point from the repeats' spread (+-1 sd of the paired ratios), None for single runs."""

    label: str
    r_over_h: tuple[float, ...]
    ratio_pct: tuple[float, ...]
    band_pct: tuple[tuple[float, float] | None, ...]
    runs: tuple[int, ...]


@dataclass(frozen=True)
class RatioFigure:
    """What the R'_Fz-against-r/h figure shows: the simulated series, Eq. 9's curve
    (`theory`: r/h and percent) and the paper's measured points (r/h, percent)."""

    series: tuple[RatioSeries, ...]
    theory: tuple[np.ndarray, np.ndarray]
    paper: tuple[tuple[float, float], ...]
    title: str


def plot_ratio_vs_r_over_h(figure: RatioFigure, path: Path) -> None:
    """R'_Fz against r/h: each series with its band, Eq. 9's curve, the paper's points labelled."""
    fig, ax = plt.subplots(figsize=(7, 4.5), dpi=110)
    ks, theory_pct = figure.theory
    ax.plot(ks, theory_pct, "k--", lw=1, label="Eq. 9: 1 / sqrt(1 + (r/h)^2)")
    for i, s in enumerate(figure.series):
        colour = f"C{i % 10}"
        n = max(s.runs)
        label = f"{s.label} (screwbench, {n} repeat{'s' if n > 1 else ''})"
        ax.plot(s.r_over_h, s.ratio_pct, "o-", color=colour, ms=5, label=label)
        banded = [(k, b) for k, b in zip(s.r_over_h, s.band_pct, strict=True) if b is not None]
        if banded:
            ax.fill_between([k for k, _ in banded], [b[0] for _, b in banded],
                            [b[1] for _, b in banded], color=colour, alpha=0.2, lw=0,
                            label="+-1 sd of the repeats")  # fmt: skip
    if figure.paper:
        ax.plot(*zip(*figure.paper, strict=True), "s", color="C3", mfc="none", ms=8,
                mew=1.5, label="paper, Table 5 (measured)")  # fmt: skip
        for k, pct in figure.paper:
            ax.annotate(f"{pct:.1f} %", (k, pct), textcoords="offset points", xytext=(6, 6),
                        fontsize=8, color="C3")  # fmt: skip
    ax.set_xlabel("screw parameter r/h (twist radius over pitch)")
    ax.set_ylabel("R'_Fz = F_z(screw) / F_z(linear) (%)")
    ax.set_xlim(left=-0.05)
    ax.set_title(figure.title)
    ax.grid(alpha=0.3)
    ax.legend(fontsize=8)
    fig.tight_layout()
    fig.savefig(path)
    plt.close(fig)


def _list(value: JsonValue) -> list[JsonValue]:
    if not isinstance(value, list):
        raise TypeError(f"a list expected, not {value!r}")
    return value
