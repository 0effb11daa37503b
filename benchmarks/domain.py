"""The domain benchmark: the model where users' parts are, against a fine fixed-step reference.

Industrial fits (ISO 286, `cell.fit`) H7/g6 and H7/f7 at 20, 30 and 50 mm, each draw with the
robustness benchmark's unknowns (hole tilt U(0.1, 0.5) deg at an azimuth U(0, 360), a lateral
offset U(0, 0.3) mm, mu U(0.05, 0.3), v_a U(0.5, 2) mm/s; the hole's and the peg's diameters
drawn in their zones from run.seed), run linear and screw at r/h 1, 2 and 4 at the defaults.
The first `--reference` draws of each fit also run at a uniform 0.125 ms step without error
control (the reference). Per fit it prints: the share of valid runs, those whose contact passed
through, the statuses that differ from the reference, R'_Fz per r/h and the linear F_z
against the reference's (over the draws valid in both), and the summed `wall_time_s` and
MuJoCo steps of the default runs and of the reference's (ratios of one run).

Run: python benchmarks/domain.py [--draws 4] [--reference 2] [--workers 2]
     python benchmarks/domain.py --smoke   (one fit, one short draw: seconds)
"""

from __future__ import annotations

import argparse
import math
from concurrent.futures import ProcessPoolExecutor
from pathlib import Path

import numpy as np

from screwbench import load_scenario, run_scenario
from screwbench.errors import ScrewbenchError
from screwbench.sim.validity import passed_through
from screwbench.studies.convergence import uniform_step

SCENARIO = Path(__file__).resolve().parents[1] / "scenarios" / "table5.yaml"
FITS = ("H7/g6", "H7/f7")
DIAMETERS_MM = (20, 30, 50)
STRATEGIES = {
    "linear": ["controller.strategy=linear"],
    "r/h 1": ["controller.strategy=screw", "controller.r_over_h=1"],
    "r/h 2": ["controller.strategy=screw", "controller.r_over_h=2"],
    "r/h 4": ["controller.strategy=screw", "controller.r_over_h=4"],
}
REFERENCE = uniform_step()  # a uniform 0.125 ms step, no error control
SMOKE = ["run.depth_mm=3", "run.window_mm=[1,3]"]  # the runs of --smoke


def draw_overrides(fit: str, diameter_mm: float, seed: int) -> list[str]:
    """One draw of the unknowns (module docstring) as scenario overrides."""
    rng = np.random.default_rng([seed, 0xD03A])
    tilt, azimuth = rng.uniform(0.1, 0.5), rng.uniform(0, 360)
    size, direction = rng.uniform(0, 0.3), rng.uniform(0, 2 * math.pi)
    offset = [size * math.cos(direction), size * math.sin(direction)]
    return [
        f"cell.fit={fit}",
        f"cell.hole_diameter_mm={diameter_mm}",
        f"cell.friction={rng.uniform(0.05, 0.3):.6g}",
        f"controller.insertion_speed_mm_s={rng.uniform(0.5, 2.0):.6g}",
        "misalignment.draw_tilt_deg=null",
        "misalignment.draw_offset_mm=null",
        "misalignment.draw_peg_offset_mm=null",
        f"misalignment.hole_tilt_deg={tilt:.6g}",
        f"misalignment.hole_tilt_azimuth_deg={azimuth:.6g}",
        f"misalignment.hole_offset_mm=[{offset[0]:.6g},{offset[1]:.6g}]",
        f"run.seed={seed}",
    ]


def _one(overrides: list[str]) -> dict:
    try:
        s = run_scenario(load_scenario(SCENARIO, overrides)).summary
    except ScrewbenchError as exc:  # e.g. a transition draw of a fit: refused, not simulated
        return {"status": "refused", "valid": False, "why": str(exc)}
    keys = ("status", "valid", "mean_fz_window_n", "wall_time_s", "mj_steps")
    tree = s.to_json_dict()
    return {**{k: tree.get(k) for k in keys}, "passed_through": passed_through(s.invalid_reasons)}


def _mean(values: list[float]) -> float | None:
    return sum(values) / len(values) if values else None


def _fz(runs: dict, key: tuple, name: str, setting: str, sample: list[int]) -> float | None:
    """The mean window F_z of `name` at `setting` over the draws `sample` of the fit `key`."""
    return _mean([runs[(*key, i, name, setting)]["mean_fz_window_n"] for i in sample])


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--draws", type=int, default=4, help="draws per fit and diameter")
    parser.add_argument("--reference", type=int, default=2, help="draws also run as reference")
    parser.add_argument("--workers", type=int, default=2, help="processes")
    parser.add_argument("--smoke", action="store_true", help="one fit, one short draw")
    args = parser.parse_args()
    fits = [(FITS[0], 30)] if args.smoke else [(f, d) for f in FITS for d in DIAMETERS_MM]
    draws, reference = (1, 1) if args.smoke else (args.draws, args.reference)
    strategies = dict(list(STRATEGIES.items())[:2]) if args.smoke else STRATEGIES
    jobs: list[tuple[tuple, list[str]]] = []
    for k, (fit, diameter) in enumerate(fits):
        for i in range(draws):
            base = draw_overrides(fit, diameter, 1000 * (k + 1) + i)
            extra = SMOKE if args.smoke else []
            for name, strategy in strategies.items():
                jobs.append(((fit, diameter, i, name, "default"), [*base, *strategy, *extra]))
                if i < reference:
                    ov = [*base, *strategy, *REFERENCE, *extra]
                    jobs.append(((fit, diameter, i, name, "reference"), ov))
    with ProcessPoolExecutor(args.workers) as pool:
        results = dict(zip([k for k, _ in jobs], pool.map(_one, [o for _, o in jobs]), strict=True))
    for fit, diameter in fits:
        runs = {k: v for k, v in results.items() if k[:2] == (fit, diameter)}
        default = [v for k, v in runs.items() if k[4] == "default"]
        valid = sum(bool(v["valid"]) for v in default)
        passed = sum(bool(v.get("passed_through")) for v in default)
        refused = [v["why"] for v in default if v["status"] == "refused"]
        differ = [
            (i, name, v["status"], runs[(fit, diameter, i, name, "reference")]["status"])
            for (_, _, i, name, setting), v in runs.items()
            if setting == "default"
            and (fit, diameter, i, name, "reference") in runs
            and v["status"] != runs[(fit, diameter, i, name, "reference")]["status"]
        ]
        print(f"\n== {fit} on {diameter} mm")
        print(
            f"  defaults: {valid} of {len(default)} valid, {passed} passed through a wall, "
            f"{len(refused)} refused; statuses differing from the reference on "
            f"{reference} draws: {differ or 'none'}"
        )
        for why in sorted(set(refused)):
            print(f"    refused: {why}")

        both = [
            i
            for i in range(min(reference, draws))
            if all(
                runs[(fit, diameter, i, n, s)]["valid"]
                and runs[(fit, diameter, i, n, s)]["mean_fz_window_n"]
                for n in strategies
                for s in ("default", "reference")
            )
        ]
        if both:
            key = (fit, diameter)
            lin = _fz(runs, key, "linear", "default", both)
            ref_lin = _fz(runs, key, "linear", "reference", both)
            assert lin is not None and ref_lin is not None
            change = 100 * (lin / ref_lin - 1)
            parts = [f"linear F_z {lin:.3f} N against {ref_lin:.3f} N ({change:+.2f} %)"]
            for name in list(strategies)[1:]:
                r = 100 * (_fz(runs, key, name, "default", both) or 0.0) / lin
                r_ref = 100 * (_fz(runs, key, name, "reference", both) or 0.0) / ref_lin
                parts.append(f"R' {name} {r:.2f} % against {r_ref:.2f} % ({r - r_ref:+.2f} pp)")
            print(f"  on {len(both)} draws valid in both: " + "; ".join(parts))
        for setting in ("default", "reference"):
            chosen = [v for k, v in runs.items() if k[4] == setting and k[2] < reference]
            wall = sum(v.get("wall_time_s") or 0.0 for v in chosen)
            steps = sum(v.get("mj_steps") or 0 for v in chosen)
            cost = f"{wall:.1f} s, {steps / 1e6:.3f} M steps"
            print(f"  cost on the reference's draws, {setting}: {cost}")


if __name__ == "__main__":
    main()
