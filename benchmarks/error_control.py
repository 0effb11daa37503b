"""The step's error control (`cell.error_control`, run.error_control) against fixed steps, where
users are: a tight fit (10 um radial, mu 0.25, 1.5 mm/s), the paper's cell at r/h 3, Table 5's
draws.

For each case and setting (the defaults before issue 36: 0.5 ms, 0.125 ms in the mouth, no
noslip; the default with error control; a uniform 0.25 ms step; the uniform 0.125 ms
reference) it prints per variant the valid share, the seeds whose status differs from the
reference, the deepest penetration and the mean F_z against the reference's (over the seeds
valid in both); per setting R'_Fz, the summed `wall_time_s` (the jobs interleaved, so each
setting sees the same machine load; ratios are of one run) and the MuJoCo steps taken (the
cost without the machine's noise: periods stepped again included).

Run: python benchmarks/error_control.py [--seeds 40,41,42,43,44,45,46,47] [--case tight]
     python benchmarks/error_control.py --smoke   (one short run per setting, seconds)
"""

from __future__ import annotations

import argparse
from concurrent.futures import ProcessPoolExecutor
from pathlib import Path

from screwbench import load_scenario, run_scenario
from screwbench.studies.convergence import uniform_step

SCENARIO = Path(__file__).resolve().parents[1] / "scenarios" / "table5.yaml"
TIGHT = ["cell.peg_diameter_mm=29.98", "cell.friction=0.25", "controller.insertion_speed_mm_s=1.5"]
SCREW = ["controller.strategy=screw"]
CASES = {  # name: (overrides, {variant: overrides})
    "tight": (TIGHT, {"linear": [], "r/h 1": [*SCREW, "controller.r_over_h=1"]}),
    "rh3": ([], {"linear": [], "r/h 3": [*SCREW, "controller.r_over_h=3"]}),
    "table5": ([], {"linear": [], "r/h 1": [*SCREW, "controller.r_over_h=1"]}),
}
SETTINGS = {
    "before (0.5 ms, 0.125 in the mouth, no control, no noslip)": [
        "run.error_control=false",
        "run.mouth_timestep_ms=0.125",
        "cell.contact.noslip_iterations=0",
    ],
    "default (error control, 0.5 ms)": [],
    "uniform 0.25 ms": uniform_step(0.25),
    "reference 0.125 ms": uniform_step(),
}
REFERENCE = "reference 0.125 ms"
SMOKE = ["run.depth_mm=2", "run.window_mm=[0,2]"]  # the runs of --smoke


def _one(overrides: list[str]) -> dict:
    tree = run_scenario(load_scenario(SCENARIO, overrides)).summary.to_json_dict()
    keys = ("status", "valid", "max_penetration_mm", "mean_fz_window_n", "wall_time_s", "mj_steps")
    extra = ("refined_periods", "unresolved_periods", "loaded_periods")
    return {k: tree.get(k) for k in (*keys, *extra)}


def _mean(values: list[float]) -> float | None:
    return sum(values) / len(values) if values else None


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--seeds", default="40,41,42,43,44,45,46,47", help="run.seed values")
    parser.add_argument("--case", choices=list(CASES), action="append", help="default: all")
    parser.add_argument("--workers", type=int, default=2, help="processes")
    parser.add_argument("--smoke", action="store_true", help="one short run per setting")
    args = parser.parse_args()
    seeds = [int(s) for s in args.seeds.split(",")][: 1 if args.smoke else None]
    cases = args.case or (["tight"] if args.smoke else list(CASES))
    jobs = []  # interleaved: seed, then variant, then setting
    for case in cases:
        base, variants = CASES[case]
        for seed in seeds:
            for variant, extra in variants.items():
                for setting, fixed in SETTINGS.items():
                    ov = [*base, *extra, *fixed, f"run.seed={seed}", *(SMOKE if args.smoke else [])]
                    jobs.append(((case, variant, setting, seed), ov))
    with ProcessPoolExecutor(args.workers) as pool:
        results = dict(zip([k for k, _ in jobs], pool.map(_one, [o for _, o in jobs]), strict=True))
    for case in cases:
        _, variants = CASES[case]
        print(f"\n== {case}")
        for setting in SETTINGS:
            wall, steps, line = 0.0, 0, []
            fz: dict[str, list[float]] = {}
            for variant in variants:
                rows = [(s, results[(case, variant, setting, s)]) for s in seeds]
                ref = {s: results[(case, variant, REFERENCE, s)] for s in seeds}
                valid = sum(bool(r["valid"]) for _, r in rows)
                differ = [s for s, r in rows if r["status"] != ref[s]["status"]]
                both = [s for s, r in rows if r["valid"] and ref[s]["valid"]]
                both = [s for s in both if results[(case, variant, setting, s)]["mean_fz_window_n"]]
                mine = [results[(case, variant, setting, s)]["mean_fz_window_n"] for s in both]
                theirs = [ref[s]["mean_fz_window_n"] for s in both]
                fz[variant] = mine
                mean, ref_mean = _mean(mine), _mean(theirs)
                dev = 100 * (mean / ref_mean - 1) if mean is not None and ref_mean else None
                wall += sum(r["wall_time_s"] for _, r in rows)
                steps += sum(r["mj_steps"] or 0 for _, r in rows)
                pen = max(1e3 * (r["max_penetration_mm"] or 0) for _, r in rows)
                dev_txt = f"{dev:+.2f} %" if dev is not None else "n/a"
                line.append(
                    f"{variant}: {valid}/{len(rows)} valid, statuses differing from the "
                    f"reference {differ or 'none'}, deepest {pen:.1f} um, F_z vs ref {dev_txt}"
                )
            names = list(variants)
            lin, scr = _mean(fz[names[0]]), _mean(fz[names[1]])
            ratio = f", R'_Fz {100 * scr / lin:.2f} %" if lin and scr else ""
            print(f"  {setting}: wall {wall:.1f} s, {steps / 1e6:.3f} M MuJoCo steps{ratio}")
            for text in line:
                print(f"    {text}")


if __name__ == "__main__":
    main()
