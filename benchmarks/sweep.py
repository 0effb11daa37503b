"""Sweep throughput: runs per minute on 1 and 2 local workers and on a 2-worker Dask LocalCluster.

Usage: python benchmarks/sweep.py [--runs N]. The runs are the Table 5 scenario shortened to
12 mm, over a range of hole tilts (each run is different work, as in a real sweep). Every
figure is measured in this one process, one after another.
`--smoke`: 2 runs 1 mm deep (seconds; the Dask cluster's start-up most of them).
"""

from __future__ import annotations

import argparse
import tempfile
import time
from pathlib import Path
from typing import Any

from screwbench.jobs import Job, run_jobs

SCENARIO = Path(__file__).resolve().parents[1] / "scenarios" / "table5.yaml"


TWELVE_MM = ("run.depth_mm=12", "run.window_mm=[8,11]")
SMOKE = ("run.depth_mm=1", "run.window_mm=[0,1]")  # the runs of --smoke


def jobs(n: int, depth: tuple[str, ...] = TWELVE_MM) -> list[Job]:
    """`n` runs `depth` deep (its overrides), each at another hole tilt."""
    return [
        Job(f"b{i}", (*depth, f"misalignment.hole_tilt_deg={0.15 + 0.01 * i}")) for i in range(n)
    ]


def timed(n: int, depth: tuple[str, ...] = TWELVE_MM, **kwargs: Any) -> float:
    """Runs per minute of `jobs(n, depth)` through `run_jobs(**kwargs)`."""
    with tempfile.TemporaryDirectory() as tmp:
        start = time.perf_counter()
        rows = run_jobs(SCENARIO, jobs(n, depth), Path(tmp), writers=None, **kwargs)
        elapsed = time.perf_counter() - start
    assert all(r["status"] != "failed" for r in rows)
    return 60.0 * n / elapsed


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--runs", type=int, default=10)
    parser.add_argument("--smoke", action="store_true", help="2 runs 1 mm deep")
    args = parser.parse_args()
    n, depth = (2, SMOKE) if args.smoke else (args.runs, TWELVE_MM)
    one = timed(n, depth, workers=1)
    two = timed(n, depth, workers=2)
    dask = timed(n, depth, dask_local=2)  # includes starting and stopping the cluster
    print(f"{n} runs (Table 5 at {depth[0].split('=')[1]} mm):")
    print(f"  process pool, 1 worker : {one:6.1f} runs/min")
    print(f"  process pool, 2 workers: {two:6.1f} runs/min  (x{two / one:.2f})")
    print(f"  Dask LocalCluster, 2   : {dask:6.1f} runs/min  (x{dask / one:.2f})")


if __name__ == "__main__":
    main()
