"""Convergence of the Table 5 result in every numerical device (`studies.convergence`).

Runs scenarios/table5.yaml linear and screw at r/h 1 and 2 on drawn repeats (seeds 0..N-1) for
every setting of every device (mass scaling, timestep, the mouth's timestep, impratio, the friction
reference, noslip, the contact's time constant, the hole's facets, the tip mesh's facets; or of
the `--device` named) and prints, per device, the
default against its most refined setting: the change of R'_Fz (pp), of the linear F_z (%) and
of the chamfer-crossing peak |F| (%), and whether that is within the limits (0.3 pp, 2 %, 15 %),
all measured in this run. `--json FILE` writes every setting's numbers and the verdicts.

Run: python benchmarks/convergence.py [--seeds 6] [--workers 2] [--json conv.json]
     python benchmarks/convergence.py --device "tip mesh facets (256)"
(about 10 min on 2 cores with 6 seeds)
     python benchmarks/convergence.py --smoke   (one seed, the impratio device (or the
         `--device`s), 2 mm deep: seconds)
"""

from __future__ import annotations

import argparse
import dataclasses
import json
import tempfile
import time
from pathlib import Path

from screwbench.jobs import run_jobs
from screwbench.provenance import versions
from screwbench.studies.convergence import (
    DEFAULT,
    DEVICES,
    DRAWS,
    LIMITS,
    convergence_jobs,
    measure,
    verdicts,
)

SCENARIO = Path(__file__).resolve().parents[1] / "scenarios" / "table5.yaml"
SMOKE = ("run.depth_mm=2", "run.window_mm=[0,2]")  # the runs of --smoke
SMOKE_DEVICE = "friction regularisation: impratio (10)"


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--seeds", type=int, default=6, help="drawn repeats (at least 5)")
    parser.add_argument("--workers", type=int, default=None)
    parser.add_argument("--json", type=Path, help="write the numbers and verdicts here")
    parser.add_argument(
        "--draws",
        choices=list(DRAWS),
        default="table5",
        help="whose cell: Table 5's draws (default), a tight fit (10 um radial, mu 0.25, 1.5 "
        "mm/s) or an ISO 286 H7/g6 fit at mu 0.25",
    )
    parser.add_argument(
        "--device",
        action="append",
        choices=list(DEVICES),
        metavar="NAME",
        help="only this device (repeatable; default every one): " + "; ".join(DEVICES),
    )
    parser.add_argument("--smoke", action="store_true", help="one seed, one device, 2 mm deep")
    args = parser.parse_args()
    start = time.perf_counter()
    if args.smoke:
        args.seeds = 1
        jobs = [
            dataclasses.replace(job, overrides=(*job.overrides, *SMOKE))
            for job in convergence_jobs(1, args.device or [SMOKE_DEVICE], args.draws)
        ]
    else:
        jobs = convergence_jobs(args.seeds, args.device, args.draws)
    with tempfile.TemporaryDirectory() as tmp:
        rows = run_jobs(
            SCENARIO,
            jobs,
            Path(tmp) / "sweep",
            workers=args.workers,
            writers=None,
        )
    measured = measure(rows)
    verdict = verdicts(measured)
    print(f"{args.draws}, {args.seeds} drawn repeats; R'_Fz (%) at r/h 1 / 2, linear F_z (N), "
          "chamfer peak |F| (N), deepest penetration (um), wall s per run")  # fmt: skip
    for name, m in measured.items():
        print(
            f"  {name:30s} {m['r/h 1']:6.2f} {m['r/h 2']:6.2f}  {m['linear_fz_n']:8.3f}  "
            f"{m['chamfer_peak_n']:6.2f}  {m['max_penetration_um']:6.2f}  "
            f"{m['wall_s_per_run']:5.2f}  not valid {m['not_valid']}"
        )
    print(f"Default against the most refined setting (limits {LIMITS}):")
    for name, v in verdict.items():
        at_limit = v["refined"] == DEFAULT  # the default is the limit: what switching it on moves
        verdict_text = "converged" if v["converged"] else "NOT CONVERGED"
        print(
            f"  {name:58s} vs {'(on)' if at_limit else v['refined']:28s} R' "
            f"{v['ratio_pp']:5.2f} pp  F_z {v['fz_pct']:5.2f} %  peak {v['peak_pct']:5.1f} %  "
            f"{'default is the limit' if at_limit else verdict_text}"
        )
    if args.json:
        args.json.write_text(
            json.dumps(
                {
                    "seeds": args.seeds,
                    "draws": args.draws,
                    "limits": LIMITS,
                    "devices": {
                        n: {"settings": d.settings, "refined": d.refined}
                        for n, d in DEVICES.items()
                    },  # fmt: skip
                    "measured": measured,
                    "verdicts": verdict,
                    "versions": versions(),
                    "wall_s": time.perf_counter() - start,
                },
                indent=1,
            )
            + "\n"
        )
        print(f"written to {args.json}")


if __name__ == "__main__":
    main()
