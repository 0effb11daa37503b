"""Table 4 away from its defaults: the taper's R_h per row (at the peaks of F_z and M_z, the
paper's reading, and from the strokes' steady ends) with each unknown the paper leaves open at
the ends of its range, and the numerical devices moved toward their refined limits; per case
the RMS against the paper and whether R_h rises with r/h (docs/experiments.md, section 2).

Run: python benchmarks/table4_sensitivity.py [--cases baseline,taper_30,...] [--workers 2]
     python benchmarks/table4_sensitivity.py --smoke   (the baseline, linear and r/h 1, on a
         10 mm taper 5 mm deep: seconds)
"""

from __future__ import annotations

import argparse
import math
from concurrent.futures import ProcessPoolExecutor
from pathlib import Path
from typing import Any

from screwbench import paper, run_scenario
from screwbench.scenario import load_scenario

TAPER = Path(__file__).resolve().parents[1] / "scenarios" / "interference_taper.yaml"
ROWS = [0.0, 0.3, 0.6, 1.0, 2.0, 4.0]
# the runs of --smoke: the taper engages 2 mm in (at 8 mm on the shipped 40 mm one)
SMOKE = ["interference.taper_length_mm=10", "run.depth_mm=5", "run.window_mm=[2,5]"]

# name -> (what it is, its overrides)
CASES = {
    "baseline": ("the shipped scenario", []),
    "taper_30": ("unknown: taper length 30 mm (tan alpha 0.083)",
                 ["interference.taper_length_mm=30"]),
    "taper_50": ("unknown: taper length 50 mm (tan alpha 0.05)",
                 ["interference.taper_length_mm=50"]),
    # (the body chatters at r/h 4 at 0.5 ms: it runs with the step refined, where it does not)
    "mu_1": ("unknown: rubber friction 1.0", ["cell.friction=1.0"]),
    "rate_0.2": ("unknown: rubber friction ~ v^0.2 (1.33x at r/h 4)",
                 ["interference.friction_speed_exponent=0.2"]),
    "body": ("unknown: the engaged rubber twists (free length 0; 0.125 ms)",
             ["interference.rubber_free_length_mm=0", "run.timestep_ms=0.125",
              "run.mouth_timestep_ms=null"]),
    "free_5": ("unknown: a solid rubber body held 5 mm above the bore (free length 5 mm)",
               ["interference.rubber_free_length_mm=5"]),
    "free_20": ("unknown: a solid rubber body held 20 mm above the bore",
                ["interference.rubber_free_length_mm=20"]),
    "patch_1g": ("device: patch mass 1 g", ["interference.patch_mass_kg=0.001"]),
    "stiff_half": ("device: contact stiffness 2.5e5 N/m",
                   ["interference.contact_stiffness_n_m=2.5e5"]),
    "dt_0.125": ("device: time step 0.125 ms",
                 ["run.timestep_ms=0.125", "run.mouth_timestep_ms=null"]),
}  # fmt: skip


def _run(job: tuple[str, float, tuple[str, ...]]) -> tuple[str, float, dict[str, Any]]:
    """One row `k` (r/h, 0 for linear) of `case`, with the overrides `extra` after its own."""
    case, k, extra = job
    strategy = ["controller.strategy=linear"] if k == 0 else [f"controller.r_over_h={k:g}"]
    scenario = load_scenario(TAPER, [*CASES[case][1], *strategy, *extra])
    return case, k, run_scenario(scenario).summary.to_json_dict()  # (its extra keys: f_a, M_t, h_W)


def _rms(values: dict[float, float]) -> float:
    """The RMS of R_h (%) against the paper's over the rows of `values`."""
    diffs = [v - 100 * paper.TABLE4[k][2] / paper.TABLE4[k][3] for k, v in values.items()]
    return math.sqrt(sum(d * d for d in diffs) / len(diffs))


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--cases", default=",".join(CASES), help="comma-separated case names")
    parser.add_argument("--workers", type=int, default=2)
    parser.add_argument("--smoke", action="store_true", help="the baseline's 2 rows, 5 mm deep")
    args = parser.parse_args()
    cases = ["baseline"] if args.smoke else args.cases.split(",")
    rows_rh, extra = ([0.0, 1.0], tuple(SMOKE)) if args.smoke else (ROWS, ())
    jobs = [(c, k, extra) for c in cases for k in rows_rh]
    with ProcessPoolExecutor(args.workers) as pool:
        results = {(c, k): s for c, k, s in pool.map(_run, jobs)}
    paper_rh = [f"{100 * paper.TABLE4[k][2] / paper.TABLE4[k][3]:5.1f}" for k in rows_rh[1:]]
    print(f"{'':12s} R_h % at r/h {', '.join(f'{k:g}' for k in rows_rh[1:])}")
    print(f"{'paper':12s} {' '.join(paper_rh)}")
    for case in cases:
        rows = {k: results[case, k] for k in rows_rh}
        invalid = sorted({k for k, s in rows.items() if s.get("invalid_reasons")})
        line = [f"{case:12s}"]
        for key, name in (("h_w_peaks_mm", "peaks"), ("h_w_mm", "steady")):
            rh = {k: 100 * rows[k][key] / rows[k]["h_w_theory_mm"] for k in rows_rh[1:]}
            v = list(rh.values())
            rising = all(b > a for a, b in zip(v[:-1], v[1:], strict=True))
            line.append(
                f"{name} {' '.join(f'{v:5.1f}' for v in rh.values())} "
                f"(RMS {_rms(rh):4.1f} pp, {'rising' if rising else 'not rising'})"
            )
        fa = " ".join(f"{rows[k]['fa_peak_n']:5.1f}" for k in rows_rh)
        mt = " ".join(f"{rows[k]['mt_peak_nm']:5.3f}" for k in rows_rh[1:])
        line.append(f"peak f_a N {fa} | M_t N m {mt}")
        if invalid:
            line.append(f"INVALID at r/h {invalid}")
        print(" | ".join(line), f"  [{CASES[case][0]}]", flush=True)


if __name__ == "__main__":
    main()
