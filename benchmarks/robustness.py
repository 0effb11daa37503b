"""Robustness benchmark: the clearance-fit result over 200 seeded draws of the unknowns.

Runs scenarios/robustness.yaml (each draw: hole tilt U(0.1, 0.5) deg at an azimuth U(0, 360),
a lateral offset U(0, 0.3) mm, clearance U(0.01, 0.1) mm, mu U(0.05, 0.3), v_a U(0.5, 2) mm/s;
linear and screw at r/h 1 and 2 on the same draw) and prints, measured in this run: status
counts, aborts from numerical causes, the deepest penetration (window and anywhere) against
the validity limit, R'_Fz - Eq. 9 (spread over draws and over eight azimuth bins), the +turn vs
-turn stroke difference and the fraction of draws without contact in the window.
Writes robustness.json and robustness.png into the output folder (docs/robustness.md).
`--reference N` also runs the first N draws at a uniform 0.125 ms step without error control
(into OUT/reference) and prints the statuses that differ from it, and R'_Fz and the linear F_z
against it over the draws valid in both.

Run: python benchmarks/robustness.py [--samples 200] [--workers 2] [--out runs/robustness]
     [--reference 30]
(a second run into the same folder reuses the finished runs).
     python benchmarks/robustness.py --smoke   (one draw 3 mm deep, also as the
         reference, into a temporary folder unless --out: seconds)
"""

from __future__ import annotations

import argparse
import json
import tempfile
import time
from collections.abc import Sequence
from pathlib import Path
from typing import Any

from screwbench.studies.random_sweep import run_sweep_file
from screwbench.studies.robustness import analyse, format_report, plot_report

SWEEP = Path(__file__).resolve().parents[1] / "scenarios" / "robustness.yaml"
REFERENCE = ["run.error_control=false", "run.mouth_timestep_ms=null", "run.timestep_ms=0.125"]
# the runs of --smoke: no draw's F_z resolved in the window, each R' line "no usable draw" (at
# 2 mm one draw is usable, and `format_report` fails on the SD of a single draw)
SMOKE = ["run.depth_mm=3", "run.window_mm=[1,3]"]


def _by_run(rows: list[dict]) -> dict[tuple[str, int], dict]:
    """Each row's summary by (variant, draw)."""
    out = {}
    for row in rows:
        raw = row.get("summary")
        summary = json.loads(raw) if isinstance(raw, str) else (raw or {})
        out[(row["variant"], int(row["sample"]))] = summary
    return out


def compare_with_reference(rows: list[dict], reference: list[dict]) -> str:
    """Statuses unlike the reference's, and R'_Fz and linear F_z against it (valid in both)."""
    runs, ref = _by_run(rows), _by_run(reference)
    pairs = [(k, runs[k], ref[k]) for k in sorted(ref) if k in runs]
    differ = [
        (k, a.get("status"), b.get("status"))
        for k, a, b in pairs
        if a.get("status") != b.get("status")
    ]
    invalid = sum(not a.get("valid") for _, a, _ in pairs)
    lines = [
        f"  against a uniform 0.125 ms reference, {len(pairs)} runs on "
        f"{len({k[1] for k, _, _ in pairs})} draws: {invalid} default runs invalid, "
        f"{len(differ)} statuses differ",
    ]
    lines += [f"    {v} draw {i}: {a} (reference {b})" for (v, i), a, b in differ]
    samples = sorted({k[1] for k, _, _ in pairs})

    def fz(table: dict[tuple[str, int], dict[str, Any]], variant: str, i: int) -> float | None:
        row = table.get((variant, i))
        if row is None or not row.get("valid") or row.get("status") != "inserted":
            return None
        return float(row["mean_fz_window_n"]) if row.get("mean_fz_window_n") else None

    for variant in sorted({k[0] for k, _, _ in pairs} - {"linear"}):
        ratios = []  # (this run's, the reference's) screw / linear F_z, draws valid in both
        for i in samples:
            mine, mine_lin = fz(runs, variant, i), fz(runs, "linear", i)
            theirs, theirs_lin = fz(ref, variant, i), fz(ref, "linear", i)
            if mine and mine_lin and theirs and theirs_lin:
                ratios.append((mine / mine_lin, theirs / theirs_lin))
        if not ratios:
            continue
        r_run = sum(r for r, _ in ratios) / len(ratios)
        r_ref = sum(r for _, r in ratios) / len(ratios)
        lines.append(
            f"    {variant}: R'_Fz {100 * r_run:.2f} % against {100 * r_ref:.2f} % "
            f"({100 * (r_run - r_ref):+.2f} pp, mean over {len(ratios)} draws)"
        )
    errors = []  # the linear F_z against the reference's, draws valid in both
    for i in samples:
        mine_lin, theirs_lin = fz(runs, "linear", i), fz(ref, "linear", i)
        if mine_lin and theirs_lin:
            errors.append(mine_lin / theirs_lin - 1)
    if errors:
        lines.append(
            f"    linear F_z against the reference: mean {100 * sum(errors) / len(errors):+.2f} %, "
            f"worst {100 * max(errors, key=abs):+.2f} % ({len(errors)} draws)"
        )
    wall = lambda t: sum(float(r.get("wall_time_s") or 0) for r in t)  # noqa: E731
    steps = lambda t: sum(float(r.get("mj_steps") or 0) for r in t)  # noqa: E731
    sub, reference_runs = [a for _, a, _ in pairs], [b for _, _, b in pairs]
    if wall(reference_runs) and steps(reference_runs):
        lines.append(
            f"    cost against the reference: wall {wall(sub) / wall(reference_runs):.2f}x, "
            f"MuJoCo steps {steps(sub) / steps(reference_runs):.2f}x"
        )
    return "\n".join(lines)


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--samples", type=int, default=200, help="draws (3 runs each)")
    parser.add_argument("--workers", type=int, default=None, help="processes (default: cores)")
    parser.add_argument("--out", type=Path, help="output folder (default runs/robustness)")
    parser.add_argument(
        "--reference", type=int, default=0, help="first N draws also at a uniform 0.125 ms step"
    )
    parser.add_argument("--smoke", action="store_true", help="one short draw, also as reference")
    args = parser.parse_args()
    if not args.smoke:
        benchmark(args.out or Path("runs/robustness"), args.samples, args.workers, args.reference)
        return
    with tempfile.TemporaryDirectory() as tmp:
        benchmark(args.out or Path(tmp) / "robustness", 1, args.workers, 1, SMOKE)


def benchmark(
    out: Path,
    samples: int,
    workers: int | None,
    reference_draws: int,
    extra: Sequence[str] = (),
) -> None:
    """The benchmark's `samples` draws (their runs with the overrides `extra`) into `out`, the
    first `reference_draws` also at the reference step into `out`/reference."""
    start = time.perf_counter()
    result = run_sweep_file(SWEEP, out, workers=workers, samples=samples, overrides=list(extra))
    report = analyse(result.rows)
    print(format_report(report))
    print(f"  wall time {time.perf_counter() - start:.0f} s ({out})")
    (out / "robustness.json").write_text(json.dumps(report.to_dict(), indent=2))
    plot_report(report, out / "robustness.png")
    if reference_draws:
        reference = run_sweep_file(
            SWEEP,
            out / "reference",
            workers=workers,
            samples=reference_draws,
            overrides=[*REFERENCE, *extra],
        )
        print(compare_with_reference(result.rows, reference.rows))
        print(f"  wall time with the reference {time.perf_counter() - start:.0f} s")


if __name__ == "__main__":
    main()
