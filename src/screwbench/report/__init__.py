"""`screwbench report`: the paper's three experiments, run (or reused) and set side by side.

Families (each a sweep folder under OUT/runs/, resumed by `screwbench.jobs`):
- point contact: Table 1 (30 mm aluminium, 0.1 mm/s, eight r/h) and the three settings of
  Table 2 (Section V.A);
- interference: the Table 3 strokes on the paper's taper peg (Table 4) and on a straight peg
  where Eq. 35-36 hold in closed form (Section V.B);
- clearance: Table 5 with seeded repeats and the Fig. 19 speed study (Section V.C).

Writes report.md and a self-contained report.html (figures embedded), plus figures/*.png.


The package: `families` (what runs), `tables`, `figures`, `render` (the pages).
"""

from __future__ import annotations

import time
from pathlib import Path

from screwbench.jobs.size import check_size
from screwbench.outputs.folders import claim_folder, folder_lock
from screwbench.report.families import Plan, run_families
from screwbench.report.render import write_report


def build_report(
    out: Path,
    quick: bool = False,
    workers: int | None = None,
    progress=None,
    repeats: int | None = None,
    yes: bool = False,
) -> Path:
    """Run or reuse the families and write the report into the report folder `out` (new,
    empty, or a screwbench report folder: `outputs.folders`). A finished run is reused only if
    its fingerprint still matches (`jobs`). `repeats`: Table 5's repeats (default 100,
    10 with `quick`)."""
    start = time.perf_counter()
    plan = Plan.of(quick, repeats)
    check_size(plan.runs, yes)
    out = claim_folder(Path(out), "report")
    with folder_lock(out):
        results = run_families(out, plan, workers, progress)
        return write_report(out, results, plan, time.perf_counter() - start)
