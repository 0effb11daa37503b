"""The `screwbench` command line.

Bad input (unknown robot, invalid parameter, unusable URDF) prints one line naming the
parameter and exits 2; nothing is written in that case.
"""

from __future__ import annotations

import argparse
import math
import sys
from pathlib import Path

from screwbench.errors import ScrewbenchError


def _cell_check(args: argparse.Namespace) -> int:
    import mujoco
    import numpy as np

    from screwbench import CellConfig, build_cell
    from screwbench import cell_probe as probe
    from screwbench.friction_probe import screw_slide

    cell = build_cell(CellConfig(robot=args.robot))
    cfg = cell.config
    if args.export_xml:
        Path(args.export_xml).write_text(cell.spec.to_xml())
    data = cell.make_data()
    s = 15e-6
    # 8 directions on face normals, 8 towards polygon vertices (a round peg sees ~the same).
    n = cfg.hole_facets
    azimuths = [k * math.pi / 8 + (math.pi / n if k % 2 else 0.0) for k in range(16)]
    clearances = [probe.radial_clearance_m(cell, data, a, probe_offset_m=s) for a in azimuths]
    pen = [probe.side_load_penetration(cell, load).max_penetration_m for load in (10.0, 100.0)]
    agree = probe.kinematic_agreement(cell, samples=100)
    k = 1.0
    slide = screw_slide(cell, k)
    rest = cell.make_data()
    for _ in range(int(round(0.3 / cell.model.opt.timestep))):
        mujoco.mj_step(cell.model, rest)
    wrench = cell.read_wrench(rest, cell.wrench_reader())
    um = 1e6
    print(
        f"screwbench cell check: {cell.profile.name}, timestep {cfg.timestep_s * 1e3:g} ms, "
        f"{cfg.hole_facets} wall facets, {cfg.contact.cone} cone, mu = {cfg.friction}"
    )
    print(
        f"  radial clearance, {len(clearances)} directions (mj_geomDistance): "
        f"{min(clearances) * um:.3f} .. {max(clearances) * um:.3f} um "
        f"(nominal {cfg.radial_clearance_m * um:.3f} um)"
    )
    print(
        f"  deepest penetration at 10 N / 100 N side load:     "
        f"{pen[0] * um:.3f} / {pen[1] * um:.3f} um "
        f"(limit {0.1 * cfg.radial_clearance_m * um:.1f} um)"
    )
    print(
        f"  Pinocchio vs MuJoCo, 100 configurations:           pose {agree.position_m:.1e} m, "
        f"{agree.rotation_rad:.1e} rad; Jacobian vs mj_jacSite {agree.jacobian_mj:.1e}, "
        f"vs finite differences {agree.jacobian_fd:.1e}"
    )
    print(
        f"  screw twist r/h = {k:g} along the wall (F/T sensor): mu_a/mu = "
        f"{slide.mu_a / cfg.friction:.4f} (Eq. 9: {1 / math.sqrt(1 + k * k):.4f}), "
        f"f_t/f_a = {slide.tangential_n / slide.axial_n:.4f} (Eq. 6: {k:.4f}), "
        f"N = {slide.normal_n:.1f} N"
    )
    print(
        f"  sensor at rest, tool load compensated:             "
        f"|F| = {np.linalg.norm(wrench[:3]):.4f} N, |M| = {np.linalg.norm(wrench[3:]):.5f} N m"
    )
    if args.export_xml:
        print(f"  MJCF written to {args.export_xml}")
    return 0


def build_parser() -> argparse.ArgumentParser:
    from screwbench.robots import ROBOT_NAMES

    parser = argparse.ArgumentParser(prog="screwbench", description=__doc__.splitlines()[0])
    sub = parser.add_subparsers(dest="command", required=True)
    cell = sub.add_parser("cell", help="build the simulated cell and measure it")
    cell.add_argument(
        "--check",
        action="store_true",
        required=True,
        help="print measured clearance, penetration, Pinocchio/MuJoCo agreement "
        "and friction reallocation",
    )
    cell.add_argument("--robot", default="irb1200_5_09", choices=ROBOT_NAMES)
    cell.add_argument("--export-xml", metavar="PATH", help="also write the cell as MJCF")
    cell.set_defaults(func=_cell_check)
    return parser


def main(argv: list[str] | None = None) -> int:
    """Entry point of `screwbench`; returns the exit code."""
    args = build_parser().parse_args(argv)
    try:
        return args.func(args)
    except ScrewbenchError as exc:
        print(f"screwbench: {exc}", file=sys.stderr)
        return 2


if __name__ == "__main__":
    sys.exit(main())
