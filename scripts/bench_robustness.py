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

Run: python scripts/bench_robustness.py [--samples 200] [--workers 2] [--out runs/robustness]
     [--reference 30]
(a second run into the same folder reuses the finished runs).
"""

from __future__ import annotations

import argparse
import json
import time
from pathlib import Path

from screwbench.studies.random_sweep import run_sweep_file
from screwbench.studies.robustness import analyse, format_report, plot_report

SWEEP = Path(__file__).resolve().parents[1] / "scenarios" / "robustness.yaml"
REFERENCE = ["run.error_control=false", "run.mouth_timestep_ms=null", "run.timestep_ms=0.125"]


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

    def fz(table: dict, variant: str, i: int) -> float | None:
        row = table.get((variant, i))
        ok = row is not None and row.get("valid") and row.get("status") == "inserted"
        return float(row["mean_fz_window_n"]) if ok and row.get("mean_fz_window_n") else None

    for variant in sorted({k[0] for k, _, _ in pairs} - {"linear"}):
        both = [
            i
            for i in samples
            if None
            not in (
                fz(runs, variant, i),
                fz(runs, "linear", i),
                fz(ref, variant, i),
                fz(ref, "linear", i),
            )
        ]
        if not both:
            continue
        r_run = sum(fz(runs, variant, i) / fz(runs, "linear", i) for i in both) / len(both)
        r_ref = sum(fz(ref, variant, i) / fz(ref, "linear", i) for i in both) / len(both)
        lines.append(
            f"    {variant}: R'_Fz {100 * r_run:.2f} % against {100 * r_ref:.2f} % "
            f"({100 * (r_run - r_ref):+.2f} pp, mean over {len(both)} draws)"
        )
    lin = [i for i in samples if fz(runs, "linear", i) and fz(ref, "linear", i)]
    if lin:
        errors = [fz(runs, "linear", i) / fz(ref, "linear", i) - 1 for i in lin]
        lines.append(
            f"    linear F_z against the reference: mean {100 * sum(errors) / len(errors):+.2f} %, "
            f"worst {100 * max(errors, key=abs):+.2f} % ({len(lin)} draws)"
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
    parser.add_argument("--out", type=Path, default=Path("runs/robustness"))
    parser.add_argument(
        "--reference", type=int, default=0, help="first N draws also at a uniform 0.125 ms step"
    )
    args = parser.parse_args()
    start = time.perf_counter()
    result = run_sweep_file(SWEEP, args.out, workers=args.workers, samples=args.samples)
    report = analyse(result.rows)
    print(format_report(report))
    print(f"  wall time {time.perf_counter() - start:.0f} s ({args.out})")
    (args.out / "robustness.json").write_text(json.dumps(report.to_dict(), indent=2))
    plot_report(report, args.out / "robustness.png")
    if args.reference:
        reference = run_sweep_file(
            SWEEP,
            args.out / "reference",
            workers=args.workers,
            samples=args.reference,
            overrides=REFERENCE,
        )
        print(compare_with_reference(result.rows, reference.rows))
        print(f"  wall time with the reference {time.perf_counter() - start:.0f} s")


if __name__ == "__main__":
    main()
