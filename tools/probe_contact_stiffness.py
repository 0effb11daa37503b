"""The contact's static stiffness against the step under MuJoCo's discrete integrator
(docs/contact_model.md), and R'_Fz's change from the default step to 0.25 ms.

MuJoCo 4's discrete integrator scales each constraint row's regulariser by its row factor rho
(`cell.row_factor`); the cell solves the contact's impedance for the peg's constraint mass over
the rho of a lateral row at its tip (`cell.pairs`), so that the static stiffness is Hertz's at
every step. The table presses the peg, 10 mm into the bore, on the wall and prints, per step,
the deepest contact's F / (k_n r), 1 / rho of its own row and 1 / rho the cell solved for.
`--seeds` then runs linear and screw (r/h 1) at the default step and at 0.25 ms.

Run: python tools/probe_contact_stiffness.py [--push-n 100] [--seeds 40,41,42] [--tight]
"""

from __future__ import annotations

import argparse
from pathlib import Path

import mujoco
import numpy as np

from screwbench import build_cell, load_scenario, run_scenario
from screwbench.cell.frames import pose
from screwbench.cell.pairs import contact_radii_m
from screwbench.cell.probe import place_tool
from screwbench.cell.row_factor import peg_contact_row_factor, row_factor
from screwbench.cell.run_state import RunState
from screwbench.cell.stepping import Stepper
from screwbench.experiments.base import insertion_summary

TABLE5 = Path(__file__).resolve().parents[1] / "scenarios" / "table5.yaml"
CENTRED = [
    "misalignment.draw_tilt_deg=null",
    "misalignment.draw_offset_mm=null",
    "misalignment.draw_peg_offset_mm=null",
]
TIGHT = ["cell.peg_diameter_mm=29.98", "cell.friction=0.25", "controller.insertion_speed_mm_s=1.5"]


def press(step_ms: float, push_n: float) -> tuple[float, float, float, float]:
    """The peg pressed on the wall from touch for 100 ms: (its deepest contact's depth,
    F / (k_n r), 1 / rho of its row, 1 / rho the cell's impedance was solved for)."""
    cell = build_cell(load_scenario(TABLE5, [*CENTRED, f"run.timestep_ms={step_ms}"]).cell_config())
    run = RunState(cell)
    model, data = run.model, run.data
    offset_m = cell.config.radial_clearance_m
    place_tool(run, cell.T_world_hole @ pose(np.eye(3), np.r_[offset_m, 0, 10e-3]))
    data.xfrc_applied[cell.peg_body, :3] = push_n * cell.T_world_hole[:3, 0]
    stepper = Stepper(run, 1e-3)
    for _ in range(100):
        stepper.advance()
    contact = data.contact
    depths = contact.includemargin - contact.dist
    k = int(np.argmax(depths))
    row = int(contact.efc_address[k])
    jac = np.zeros((data.nefc, model.nv))
    if mujoco.mj_isSparse(model):
        rows = (data.efc_J_rownnz, data.efc_J_rowadr, data.efc_J_colind)
        mujoco.mju_sparse2dense(jac, data.efc_J, *rows)
    else:
        jac[:] = data.efc_J.reshape(data.nefc, model.nv)
    cfg = cell.config
    k_n = cfg.contact.normal_stiffness_n_m(*contact_radii_m(cfg))
    stiffness = float(data.efc_force[row] / (k_n * depths[k]))
    rho_row = float(row_factor(model, data, jac[row])[0])
    solved = peg_contact_row_factor(cell.model, step_ms * 1e-3)
    return float(depths[k]), stiffness, 1.0 / rho_row, 1.0 / solved


def ratio(overrides: list[str]) -> tuple[float | None, float | None]:
    """(R'_Fz in %, linear F_z) of linear and screw at r/h 1 with `overrides`."""
    fz = []
    screw = ["controller.strategy=screw", "controller.r_over_h=1"]
    for strategy in (["controller.strategy=linear"], screw):
        s = insertion_summary(run_scenario(load_scenario(TABLE5, [*overrides, *strategy])).summary)
        fz.append(s.mean_fz_window_n if s.is_valid else None)
    if fz[0] is None or fz[1] is None:
        return None, fz[0]
    return 100.0 * fz[1] / fz[0], fz[0]


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--push-n", type=float, default=100.0, help="the press on the wall")
    parser.add_argument("--seeds", default="", help="run.seed values for the R'_Fz comparison")
    parser.add_argument("--tight", action="store_true", help="at the tight fit (10 um, mu 0.25)")
    args = parser.parse_args()
    print(f"{'step ms':>8} {'depth um':>9} {'F/(k_n r)':>10} {'1/rho row':>10} {'solved':>7}")
    for step_ms in (0.5, 0.25, 0.125, 0.0625, 0.03125):
        depth, stiffness, inv_rho, solved = press(step_ms, args.push_n)
        print(f"{step_ms:8.5g} {1e6 * depth:9.3f} {stiffness:10.3f} {inv_rho:10.3f} {solved:7.3f}")
    if not args.seeds:
        return
    seeds = [int(s) for s in args.seeds.split(",")]
    base = TIGHT if args.tight else []
    for seed in seeds:
        steps: tuple[list[str], ...] = ([], ["run.timestep_ms=0.25"])
        at = [ratio([*base, f"run.seed={seed}", *step]) for step in steps]
        text = " / ".join(
            "invalid" if r is None or f is None else f"{r:.2f} % ({f:.3f} N)" for r, f in at
        )
        print(f"seed {seed}: R'_Fz (linear F_z) at 0.5 / 0.25 ms: {text}")


if __name__ == "__main__":
    main()
