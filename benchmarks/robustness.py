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

from screwbench.studies.convergence import uniform_step
from screwbench.studies.random_sweep import run_sweep_file
from screwbench.studies.robustness import (
    analyse,
    compare_with_reference,
    format_comparison,
    format_report,
    plot_report,
)

SWEEP = Path(__file__).resolve().parents[1] / "scenarios" / "robustness.yaml"
REFERENCE = uniform_step()  # a uniform 0.125 ms step, no error control
# the runs of --smoke: no draw's F_z resolved in the window, each R' line "no usable draw"
SMOKE = ["run.depth_mm=3", "run.window_mm=[1,3]"]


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
        comparison = compare_with_reference(result.rows, reference.rows)
        print(format_comparison(comparison, "a uniform 0.125 ms reference"))
        print(f"  wall time with the reference {time.perf_counter() - start:.0f} s")


if __name__ == "__main__":
    main()
