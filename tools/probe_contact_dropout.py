"""Where a run's peg passes through a wall: the deepest contact (its two geoms) and the tip's
motion over the steps before the first contact deeper than a threshold (docs/jamming.md).

Run: python tools/probe_contact_dropout.py [--job linear_00010] [--deeper-um 40] [KEY=VALUE ...]
(`--job` picks a run of scenarios/jam_rate.yaml; overrides follow: run.mouth_timestep_ms=null
gives the uniform 0.5 ms step at which linear_00010's chamfer crossing passes through, the
default's finer step in the mouth resolves it; run.timestep_ms=0.25 or
cell.contact.native_ccd=false for the other remedies).
"""

from __future__ import annotations

import argparse
from pathlib import Path

import mujoco
import numpy as np

import screwbench.cell.stepping as stepping
from screwbench import run_scenario
from screwbench.experiments.base import insertion_summary
from screwbench.scenario import load_scenario
from screwbench.studies.random_sweep import load_sweep_file, random_jobs

SWEEP = Path(__file__).resolve().parents[1] / "scenarios" / "jam_rate.yaml"


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--job", default="linear_00010", help="a run name of jam_rate.yaml")
    parser.add_argument("--deeper-um", type=float, default=40.0)
    parser.add_argument("overrides", nargs="*")
    args = parser.parse_args()
    spec = load_sweep_file(SWEEP)
    (job,) = [j for j in random_jobs(spec) if j.name == args.job]
    history: list[tuple] = []
    found = [False]
    step = mujoco.mj_step

    def watched_step(m: mujoco.MjModel, d: mujoco.MjData, nstep: int = 1) -> None:
        for _ in range(nstep):
            step(m, d, 1)
            if found[0]:
                continue
            tip = d.geom_xpos[m.geom("peg_tip").id].copy()
            deepest, pair = 0.0, ""
            for i in range(d.ncon):
                c = d.contact[i]
                if c.dist < deepest:
                    deepest, pair = c.dist, f"{m.geom(c.geom1).name}/{m.geom(c.geom2).name}"
            history.append((d.time, tip, deepest, pair, d.ncon))
            if deepest < -1e-6 * args.deeper_um:
                found[0] = True

    stepping.mujoco.mj_step = watched_step  # the one place the cell steps MuJoCo
    scenario = load_scenario(spec.scenario, [*spec.overrides, *job.overrides, *args.overrides])
    summary = run_scenario(scenario).summary
    if found[0]:
        ref = history[-8][1]
        for t, tip, deepest, pair, ncon in history[-8:]:
            moved = np.round(1e6 * (tip - ref), 2)
            print(f"t {t:.4f} s  tip moved {moved} um  deepest {1e6 * deepest:7.2f} um  "
                  f"{pair or '-':24s} contacts {ncon}")  # fmt: skip
    else:
        print(f"no contact deeper than {args.deeper_um:g} um")
    print(
        f"{args.job}: {summary.status}, deepest {1e3 * summary.max_penetration_mm:.2f} um "
        f"at {insertion_summary(summary).max_penetration_depth_mm or 0.0:.2f} mm"
    )


if __name__ == "__main__":
    main()
