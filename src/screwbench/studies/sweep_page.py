"""A sweep's page, `index.html` in its folder: what a person opens first. The figures
(R'_Fz against r/h, the F_z overlay, a random sweep's success rate), the comparison table with
what it left out, one line per run (its status, validity, F_z, links to its folder, its plot
and its rerun recording where it has one) and the command that made it.

The page opens from the file system: every link and image is a path relative to the page, no
script, no server, nothing fetched from a network.
"""

from __future__ import annotations

import csv
import html
import json
from pathlib import Path
from typing import Any
from urllib.parse import quote

from screwbench.experiments.base import ComparisonRow
from screwbench.json_types import JsonValue
from screwbench.provenance import versions

PAGE = "index.html"
# the figures a sweep may write, in the order the page shows them, with what each shows
FIGURES = (
    ("ratio_vs_r_over_h.png", "R'_Fz against r/h: the simulation, Eq. 9 and the paper"),
    ("fz_overlay.png", "F_z against depth, every run (from just before contact)"),
    ("success_rate.png", "success rate by misalignment level"),
)
_STYLE = (
    "body{font-family:sans-serif;max-width:1150px;margin:16px auto;padding:0 12px;color:#222}"
    "table{border-collapse:collapse;font-size:13px;margin:8px 0}"
    "td,th{border:1px solid #bbb;padding:2px 6px;text-align:right}td.t,th.t{text-align:left}"
    "img{max-width:100%;border:1px solid #ddd}code{background:#f3f3f3;padding:1px 4px}"
    "tr.bad td{color:#a00}"
)


def write_sweep_page(out: Path, *, command: str) -> Path:
    """Write `out`/index.html from what the sweep wrote into `out` (comparison.json,
    results.csv, rows/, runs/, the figures); return its path. `command`: the command line that
    made the sweep, shown to copy."""
    out = Path(out)
    body = [
        f"<h1>{html.escape(out.name)}: screwbench sweep</h1>",
        f"<p>Made by <code>{html.escape(command)}</code> "
        f"({html.escape(', '.join(f'{k} {v}' for k, v in versions().items()))}). "
        "Run the same command again to resume or update it.</p>",
    ]
    comparison = _read_json(out / "comparison.json")
    if comparison:
        body += [
            "<p><b>How to read it:</b> R'_Fz is the screw insertion's mean axial force F_z over "
            "the depth window divided by the linear insertion's: R'_Fz = 57 % means the screw "
            "insertion needs 57 % of the linear insertion's axial force. Eq. 9 is the "
            "paper's theory, 1 / sqrt(1 + (r/h)^2).</p>",
            "<h2>Comparison</h2>",
            _comparison_table(comparison),
        ]
    for name, caption in FIGURES:
        if (out / name).is_file():
            body.append(
                f"<figure><img src='{quote(name)}' alt='{html.escape(caption)}'>"
                f"<figcaption>{html.escape(caption)}</figcaption></figure>"
            )
    body.append("<h2>Runs</h2>")
    if any((out / "runs").glob("*/run.rrd")):
        body.append(
            "<p>A recording opens with the command beside it, run from this page's folder (the "
            "<code>rerun</code> viewer comes with screwbench's install: "
            "<code>.venv/bin/rerun</code>).</p>"
        )
    body.append(_runs_table(out))
    files = [f for f in ("comparison.csv", "results.csv", "results.parquet",
                         "success_rates.json") if (out / f).is_file()]  # fmt: skip
    if files:
        body.append(
            "<p>Tables: "
            + ", ".join(f"<a href='{quote(f)}'>{html.escape(f)}</a>" for f in files)
            + "</p>"
        )
    page = (
        "<!doctype html><html><head><meta charset='utf-8'>"
        f"<title>{html.escape(out.name)}: screwbench sweep</title><style>{_STYLE}</style>"
        "</head><body>\n" + "\n".join(body) + "\n</body></html>\n"
    )
    path = out / PAGE
    path.write_text(page)
    return path


def _read_json(path: Path) -> Any:
    try:
        return json.loads(path.read_text())
    except (OSError, ValueError):
        return None


def _number(value: Any, spec: str) -> str:
    return "-" if value is None else format(value, spec)


def _comparison_table(rows: list[ComparisonRow]) -> str:
    """The comparison's rows: strategy, r/h, speed, runs used of runs, F_z, R'_Fz with its
    spread, Eq. 9, the paper, and the note (why a ratio is missing or runs were left out)."""
    known = {"strategy", "r_over_h", "label", "insertion_speed_mm_s", "runs", "runs_used",
             "statuses", "mean_fz_window_n", "ratio_pct", "ratio_std_pct", "theory_pct",
             "diff_pp", "paper_pct", "mean_abs_fx_window_n", "mean_abs_fy_window_n",
             "note"}  # fmt: skip
    extra = [k for k in rows[0] if k not in known] if rows else []  # a grid's other axes
    head = [*extra, "strategy", "r/h", "v_a mm/s", "runs used", "statuses", "mean F_z N",
            "R'_Fz %", "std pp", "Eq. 9 %", "diff pp", "paper %", "note"]  # fmt: skip
    lines = ["<table><tr>" + "".join(f"<th>{html.escape(h)}</th>" for h in head) + "</tr>"]
    for r in rows:
        cells = [str(r.get(k)) for k in extra] + [
            str(r.get("strategy", "")),
            _number(r.get("r_over_h"), "g"),
            _number(r.get("insertion_speed_mm_s"), "g"),
            f"{r.get('runs_used', '-')} of {r.get('runs', '-')}",
            ", ".join(str(s) for s in _listed(r.get("statuses"))),
            _number(r.get("mean_fz_window_n"), ".3f"),
            _number(r.get("ratio_pct"), ".1f"),
            _number(r.get("ratio_std_pct"), ".1f"),
            _number(r.get("theory_pct"), ".1f"),
            _number(r.get("diff_pp"), "+.1f"),
            _number(r.get("paper_pct"), ".1f"),
            str(r.get("note", "")),
        ]
        bad = r.get("runs_used") != r.get("runs") or r.get("ratio_pct") is None
        lines.append(
            f"<tr{' class=bad' if bad else ''}>"
            + "".join(
                f"<td{' class=t' if i in (0, len(cells) - 1) else ''}>{html.escape(c)}</td>"
                for i, c in enumerate(cells)
            )
            + "</tr>"
        )
    return "\n".join(lines) + "</table>"


def _run_names(out: Path) -> list[str]:
    try:
        with open(out / "results.csv", newline="") as fh:
            return [row["name"] for row in csv.DictReader(fh)]
    except (OSError, KeyError, csv.Error):
        return sorted(p.stem for p in (out / "rows").glob("*.json"))


def _runs_table(out: Path) -> str:
    """One line per run of results.csv: its status, validity (the reasons where not valid),
    F_z in the window, and links to what exists of its folder, plot and recording."""
    names = _run_names(out)
    if not names:
        return "<p>No runs finished.</p>"
    head = ["run", "status", "valid", "mean F_z N", "folder (or row)", "plot", "recording"]
    lines = ["<table><tr>" + "".join(f"<th class=t>{h}</th>" for h in head) + "</tr>"]
    for name in names:
        row = _read_json(out / "rows" / f"{name}.json") or {}
        summary = _read_json(out / "runs" / name / "summary.json") or {}
        valid = row.get("valid", summary.get("valid"))
        reasons = summary.get("invalid_reasons") or []
        folder = out / "runs" / name
        base = f"runs/{quote(name)}/"
        links = [
            f"<a href='{base}'>{html.escape(name)}/</a>"
            if folder.is_dir()
            else f"<a href='rows/{quote(name)}.json'>rows/{html.escape(name)}.json</a>"
            if (out / "rows" / f"{name}.json").is_file()
            else "-",
            f"<a href='{base}fz_vs_depth.png'>fz_vs_depth.png</a>"
            if (folder / "fz_vs_depth.png").is_file()
            else "-",
            f"<a href='{base}run.rrd'>run.rrd</a> (<code>rerun runs/{html.escape(name)}"
            "/run.rrd</code>)"
            if (folder / "run.rrd").is_file()
            else "-",
        ]
        valid_text = "yes" if valid else ("no: " + "; ".join(reasons) if reasons else "no")
        cells = [
            html.escape(name),
            html.escape(str(row.get("status", summary.get("status", "-")))),
            html.escape("-" if valid is None else valid_text),
            _number(row.get("mean_fz_window_n", summary.get("mean_fz_window_n")), ".3f"),
            *links,
        ]
        lines.append(
            f"<tr{' class=bad' if valid is False else ''}>"
            + "".join(f"<td class=t>{c}</td>" for c in cells)
            + "</tr>"
        )
    return "\n".join(lines) + "</table>"


def _listed(value: JsonValue) -> list[JsonValue]:
    return value if isinstance(value, list) else []
