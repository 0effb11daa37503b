"""What a calibration writes into its folder: `calibrated.yaml` (the scenario with the fitted
values, each with its 95 % interval, and the `calibrated:` section that draws them per run),
`calibration.json` (every number) and `calibration.html` (measured and fitted curves per log
and channel)."""

from __future__ import annotations

import base64
import html
import io
import json
from pathlib import Path
from typing import Any

import numpy as np
import yaml

from screwbench.calibration.evaluator import MEAN_CELL
from screwbench.calibration.fit import Calibration
from screwbench.calibration.residual import CHANNELS
from screwbench.json_types import JsonLikeObject, JsonObject
from screwbench.scenario.yaml_io import load_yaml
from screwbench.version import __version__

FILES = ("calibrated.yaml", "calibration.json", "calibration.html")
# The figures' axes: each channel's quantity (the environment on the peg, tool frame, moments
# about the tip) and unit, and the depth's.
AXES = {
    "fx_n": "F_x on the peg (N)",
    "fy_n": "F_y on the peg (N)",
    "fz_n": "F_z on the peg (N)",
    "mx_nm": "M_x about the tip (N m)",
    "my_nm": "M_y about the tip (N m)",
    "mz_nm": "M_z about the tip (N m)",
}
DEPTH_AXIS = "depth below the chamfer (mm)"


def to_json(cal: Calibration) -> JsonLikeObject:
    """calibration.json's content."""
    keys = []
    for i, k in enumerate(cal.keys):
        lo, hi = cal.interval(i)
        keys.append(
            {
                "key": k.name,
                "value": float(cal.values[i]),
                "interval95": [float(lo), float(hi)],
                "half_width95": _finite(cal.half_width[i]),
                "initial": k.initial,
                "bounds": [k.lo, k.hi],
                "determined": cal.determined[i],
                **({} if cal.determined[i] else {"note": "not determined by these logs"}),
            }
        )
    return {
        "scenario": str(cal.scenario_path),
        "logs": [
            {
                "file": str(log.path),
                "label": log.label,
                "controller": log.controller,
                "window_mm": [float(e[0]), float(e[-1])],
                "free_space_mm": list(free) if free is not None else None,
            }
            for log, e, free in zip(cal.logs, cal.edges, cal.free, strict=True)
        ],
        "fixed": list(cal.fixed),
        "keys": keys,
        "residual_rms": cal.residual_rms,
        "correlation": [[_finite(v) for v in row] for row in cal.correlation],
        "covariance": [[_finite(v) for v in row] for row in cal.covariance],
        "window_mm": list(cal.window_mm) if cal.window_mm else None,
        "bin_mm": cal.bin_mm,
        "evaluations": cal.evaluations,
        "simulated": cal.simulated,
        "iterations": cal.iterations,
        "difference_jacobians": cal.refreshes,
        "outside_validity": list(cal.outside_validity),
        "runs_outside_validity": cal.runs_outside,
        "warnings": list(cal.warnings),
        "wall_time_s": round(cal.wall_time_s, 1),
        "optimizer": f"scipy.optimize.least_squares (trf): {cal.message}",
        "screwbench_version": __version__,
    }


def calibrated_tree(cal: Calibration) -> JsonObject:
    """The scenario file's data with the fitted values set, the draws off (`MEAN_CELL`'s
    misalignment lines: the logs are one clamping) and the `calibrated:` section."""
    from screwbench.scenario.loading import apply_override

    tree = load_yaml(Path(cal.scenario_path).read_text()) or {}
    sets = [s for s in MEAN_CELL if s.startswith("misalignment.")] + list(cal.fixed)
    for assignment in sets + list(cal.fitted_sets):
        apply_override(tree, assignment)
    determined = [i for i, d in enumerate(cal.determined) if d]
    tree["calibrated"] = {
        "keys": [cal.keys[i].name for i in determined],
        "value": [float(cal.values[i]) for i in determined],
        "covariance": [[float(cal.covariance[i, j]) for j in determined] for i in determined],
        "bounds": [[cal.keys[i].lo, cal.keys[i].hi] for i in determined],
        "draw": True,
    }
    return tree


def calibrated_yaml(cal: Calibration) -> str:
    """calibrated.yaml's text: a comment per fitted key, then the scenario."""
    lines = [
        f"# Calibrated by screwbench {__version__} from {len(cal.logs)} log(s): "
        + ", ".join(str(log.path) for log in cal.logs),
        "# Fitted (95 % interval; the `calibrated:` section below draws the determined keys",
        "# per run.seed from their fitted distribution, so repeats carry the fit's uncertainty):",
    ]
    for i, k in enumerate(cal.keys):
        lo, hi = cal.interval(i)
        note = "" if cal.determined[i] else "  NOT DETERMINED by these logs (kept, not drawn)"
        lines.append(f"#   {k.name}: {cal.values[i]:.6g} [{lo:.6g}, {hi:.6g}]{note}")
    lines += [
        f"# WARNING: outside the model's validity at these values: {r}"
        for r in cal.outside_validity
    ]
    lines += [f"# WARNING: {w}" for w in cal.warnings]
    body = yaml.safe_dump(calibrated_tree(cal), sort_keys=False, default_flow_style=None)
    return "\n".join(lines) + "\n" + body


def write_calibration(cal: Calibration, out: Path) -> list[Path]:
    """Write `FILES` into `out`; returns their paths."""
    out.mkdir(parents=True, exist_ok=True)
    paths = [out / name for name in FILES]
    paths[0].write_text(calibrated_yaml(cal))
    paths[1].write_text(json.dumps(to_json(cal), indent=2) + "\n")
    paths[2].write_text(calibration_html(cal))
    return paths


def calibration_html(cal: Calibration) -> str:
    """A page: the fitted keys' table, then per log the six channels' measured, initial and
    fitted bin means against depth."""
    rows = []
    for i, k in enumerate(cal.keys):
        lo, hi = cal.interval(i)
        flag = "" if cal.determined[i] else "<b>not determined by these logs</b>"
        rows.append(
            f"<tr><td><code>{html.escape(k.name)}</code></td><td>{cal.values[i]:.5g}</td>"
            f"<td>{lo:.5g} – {hi:.5g}</td><td>{k.initial:.5g}</td><td>{k.lo:g} – {k.hi:g}</td>"
            f"<td>{flag}</td></tr>"
        )
    rms = ", ".join(f"{c} {v:.3g}" for c, v in cal.residual_rms.items())
    figures = "".join(
        f"<h2>{html.escape(log.label)} <small>({html.escape(_strategy(log.controller))})</small>"
        f"</h2><img alt='{html.escape(log.label)}' src='data:image/png;base64,{_figure(cal, j)}'>"
        for j, log in enumerate(cal.logs)
    )
    return (
        "<!doctype html><html><head><meta charset='utf-8'><title>screwbench calibration</title>"
        "<style>body{font-family:sans-serif;max-width:1100px;margin:auto}"
        "td,th{padding:2px 8px;text-align:left}img{width:100%}</style></head><body>"
        f"<h1>Calibration of {html.escape(str(cal.scenario_path))}</h1>{_outside(cal)}"
        f"<p>{len(cal.logs)} log{'s' if len(cal.logs) > 1 else ''}, {cal.evaluations} "
        f"simulated runs, {cal.iterations} "
        f"iterations ({cal.refreshes} with forward differences), {cal.wall_time_s:.0f} s. "
        f"Residual RMS of the bin means (N, N m): {rms}.</p>"
        "<table><tr><th>key</th><th>fitted</th><th>95 % interval</th><th>initial</th>"
        f"<th>bounds</th><th></th></tr>{''.join(rows)}</table>{figures}</body></html>"
    )


def _outside(cal: Calibration) -> str:
    """A warning when runs at the fitted values are outside the model's validity."""
    parts = []
    if cal.outside_validity:
        items = "".join(f"<li>{html.escape(r)}</li>" for r in cal.outside_validity)
        parts.append(
            "<p style='color:#a00'><b>At the fitted values, runs are outside the model's "
            f"validity</b> (docs/jamming.md): the fit is not a result.</p><ul>{items}</ul>"
        )
    if cal.warnings:
        items = "".join(f"<li>{html.escape(w)}</li>" for w in cal.warnings)
        parts.append(f"<p style='color:#a00'><b>Warnings</b></p><ul>{items}</ul>")
    return "".join(parts)


def _strategy(controller: JsonObject) -> str:
    """The log's strategy in a few words: its name, and r/h for a twist."""
    name = str(controller.get("strategy", "?"))
    twist = controller.get("r_over_h")
    return name if name == "linear" or twist is None else f"{name}, r/h {twist}"


def _figure(cal: Calibration, j: int) -> str:
    """Log j's figure (`figure`) as a base64 PNG."""
    import matplotlib.pyplot as plt

    fig = figure(cal, j)
    buffer = io.BytesIO()
    fig.savefig(buffer, format="png", dpi=80)
    plt.close(fig)
    return base64.b64encode(buffer.getvalue()).decode()


def figure(cal: Calibration, j: int) -> Any:
    """Log j's six channels' bin means (measured, initial, fitted) against depth, each axis
    labelled with its quantity and unit (`AXES`); a matplotlib Figure."""
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    edges, free = cal.edges[j], cal.free[j]
    centres = 0.5 * (edges[1:] + edges[:-1])
    if free is not None:  # the free-space bin (the sensor's zero) at its span's middle
        centres = np.concatenate([[0.5 * (free[0] + free[1])], centres])
    fig, axes = plt.subplots(2, 3, figsize=(11, 5.5), sharex=True)
    first = 1 if free is not None else 0
    series = (
        ("measured", cal.measured[j], ".-", "k"),
        ("initial", cal.initial_fit[j], ":", "0.5"),
        ("fitted", cal.fitted[j], "-", "tab:red"),
    )
    for c, ax in enumerate(axes.ravel()):
        for name, bins, style, color in series:
            ax.plot(centres[first:], bins[first:, c], style, color=color, label=name)
            if first:  # the free-space point stands apart (no line to it)
                ax.plot(centres[:1], bins[:1, c], "o", color=color, markersize=3)
        ax.set_title(CHANNELS[c])
        ax.set_ylabel(AXES[CHANNELS[c]])
        ax.grid(alpha=0.3)
    for ax in axes[1]:
        ax.set_xlabel(DEPTH_AXIS)
    axes[0, 0].legend(fontsize=8)
    fig.tight_layout()
    return fig


def _finite(value: float) -> float | None:
    return float(value) if np.isfinite(value) else None
