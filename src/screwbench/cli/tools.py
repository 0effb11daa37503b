"""`screwbench plan` (Eq. 28-32), `jamming-diagram` (Fig. 7) and `cell --check` (the cell's
own measurements, `cell.check`)."""

from __future__ import annotations

import argparse
import json
import sys
from pathlib import Path

import numpy as np

from screwbench.cli.parser import path
from screwbench.errors import ConfigError, ScrewbenchError


def plan_command(args: argparse.Namespace) -> int:
    from screwbench.planner import PlanInputs, plan

    inputs = PlanInputs(
        clearance_m=args.clearance_mm * 1e-3,
        axis_offset_m=args.axis_offset_mm * 1e-3,
        resonance_hz=args.resonance_hz,
        radius_m=args.radius_mm * 1e-3,
        speed_m_s=args.speed_mm_s * 1e-3,
        k_m=args.k_m,
        k_i=args.k_i,
        k_f=args.k_f,
        r_over_h=args.r_over_h,
        preferred_motion_step_m=args.motion_step_mm * 1e-3,
    )
    # PlanInputs is SI: name the flag, and the value as it was typed
    flags = {
        "clearance_m": "clearance_mm",
        "axis_offset_m": "axis_offset_mm",
        "radius_m": "radius_mm",
        "speed_m_s": "speed_mm_s",
    }
    try:
        result = plan(inputs)
    except ConfigError as exc:
        attr = flags.get(exc.param, exc.param)
        problem = exc.problem.split(", got")[0]
        flag = "--" + attr.replace("_", "-")
        raise ScrewbenchError(f"{flag}: {problem}, got {getattr(args, attr)}") from None
    return _print_plan(result, args.json)


def _print_plan(result, as_json: bool) -> int:
    if as_json:
        print(json.dumps(result.to_dict()))
        return 0
    print(
        f"bounds: theta_screw <= {result.theta_screw_deg_max:.4g} deg (Eq. 28), "
        f"f_screw <= {result.f_screw_hz_max:.4g} Hz (Eq. 30), "
        f"{result.r_over_h_min:.4g} <= r/h <= {result.r_over_h_max:.4g} (Eq. 32; Eq. 28 + 30)"
    )
    if not result.feasible:
        print("no feasible reciprocation:")
        for v in result.violated:
            print(f"  {v}")
        return 0
    print(
        f"choice: r/h = {result.r_over_h:.4g}, theta_screw = +-{result.theta_screw_deg:.4g} deg, "
        f"f_screw = {result.f_screw_hz:.4g} Hz, w = {result.rate_deg_s:.4g} deg/s; "
        f"scenario: controller.r_over_h={result.r_over_h:.6g} "
        f"controller.motion_step_mm={result.motion_step_mm:.6g}"
    )
    return 0


def jamming_diagram(args: argparse.Namespace) -> int:
    from screwbench.jamming_diagram import diagram_data, plot_diagram
    from screwbench.sim.summary import InsertionSummary
    from screwbench.studies.compare import load_run

    for name in ("mu", "depth_mm", "radius_mm"):
        if not getattr(args, name) > 0:
            raise ScrewbenchError(f"--{name.replace('_', '-')}: must be > 0")
    if args.r_over_h < 0:
        raise ScrewbenchError("--r-over-h: must be >= 0")
    from screwbench.outputs.folders import check_folder, claim_folder

    out = Path(args.out) if args.out else Path("runs") / "jamming_diagram"
    check_folder(out, "jamming_diagram")
    points = []
    for run in args.runs or []:
        summary = load_run(Path(run)).summary
        point = summary.jamming_point if isinstance(summary, InsertionSummary) else None
        if point is None:
            raise ScrewbenchError(f"{run}: the run never reached its depth window (no point)")
        depth = point.depth_from_mouth_mm
        if abs(depth - args.depth_mm) > 0.1 * args.depth_mm:
            print(
                f"screwbench: warning: {run}: measured at l = {depth:.1f} mm below the mouth; "
                f"the diagram is for l = {args.depth_mm:g} mm (--depth-mm), not that run's",
                file=sys.stderr,
            )
        points.append((Path(run).name, point.fx_over_fz, point.my_over_rfz))
    data = diagram_data(args.mu, args.depth_mm * 1e-3, args.radius_mm * 1e-3, args.r_over_h)
    claim_folder(out, "jamming_diagram")
    plot_diagram(data, out / "jamming_diagram.png", points)
    (out / "jamming_diagram.json").write_text(json.dumps(data, indent=2) + "\n")
    if args.json:
        print(json.dumps(data))
    else:
        print(
            f"S_linear = {data['area_linear']:.4g}, S_screw = {data['area_screw']:.4g}, "
            f"S_screw / S_linear = {data['area_ratio']:.4f} (= 1 + (r/h)^2)"
        )
        print(f"  written to {out}/: jamming_diagram.png, jamming_diagram.json")
    return 0


def cell_check(args: argparse.Namespace) -> int:
    from screwbench.cell.build import MJCF_SIGNATURE
    from screwbench.cell.check import check_cell
    from screwbench.outputs.folders import file_target, write_file
    from screwbench.sim.validity import penetration_limit_m

    if args.export_xml:
        file_target(Path(args.export_xml), "--export-xml", ours=MJCF_SIGNATURE)
    check = check_cell(args.robot)
    cfg = check.config
    if args.export_xml:
        write_file(Path(args.export_xml), check.cell.spec.to_xml())
    um, slide = 1e6, check.slide
    print(
        f"screwbench cell check: {check.cell.profile.name}, timestep {cfg.timestep_s * 1e3:g} ms, "
        f"{cfg.hole_facets} wall facets, {cfg.cone} cone, mu = {cfg.friction} (isotropic)"
    )
    print(
        f"  radial clearance, {len(check.clearances_m)} directions (mj_geomDistance): "
        f"{min(check.clearances_m) * um:.3f} .. {max(check.clearances_m) * um:.3f} um "
        f"(nominal {cfg.radial_clearance_m * um:.3f} um)"
    )
    low, high = check.penetration_m
    print(
        f"  deepest penetration at 10 N / 100 N side load:     {low * um:.3f} / {high * um:.3f} um "
        f"(limit {penetration_limit_m() * um:.1f} um)"
    )

    def diag(K: np.ndarray) -> str:
        return ", ".join(f"{v:.3g}" for v in np.diag(K))

    print(
        "  K_tcp diagonal (x, y, z N/m; rx, ry, rz N m/rad, tool frame):\n"
        f"    joints + sensor + gripper in series: {diag(check.tcp_stiffness)}\n"
        f"    before (20 Hz servos, rigid tool):   {diag(check.tcp_stiffness_before)}"
    )
    print(
        f"  modes of the arm and tool (mass-scaled, docs/contact_model.md): "
        f"{check.modes_hz.min():.1f} .. {check.modes_hz.max():.1f} Hz"
    )
    a = check.agreement
    print(
        f"  Pinocchio vs MuJoCo, 100 configurations:           pose {a.position_m:.1e} m, "
        f"{a.rotation_rad:.1e} rad; Jacobian vs mj_jacSite {a.jacobian_mj:.1e}, "
        f"vs finite differences {a.jacobian_fd:.1e}"
    )
    print(
        f"  screw twist r/h = {check.r_over_h:g} along the wall (F/T sensor): mu_a/mu = "
        f"{slide.mu_a / cfg.friction:.4f} (Eq. 9: {check.eq9_ratio:.4f}), "
        f"f_t/f_a = {slide.tangential_n / slide.axial_n:.4f} (Eq. 6: {check.r_over_h:.4f}), "
        f"N = {slide.normal_n:.1f} N"
    )
    w = check.rest_wrench
    print(
        f"  sensor at rest, tool load compensated:             "
        f"|F| = {np.linalg.norm(w[:3]):.4f} N, |M| = {np.linalg.norm(w[3:]):.5f} N m"
    )
    if args.export_xml:
        print(f"  MJCF written to {args.export_xml}")
    return 0


def add_cell(sub) -> None:
    """The `cell` subcommand."""
    from screwbench.robots import ROBOT_NAMES

    cell = sub.add_parser("cell", help="build the simulated cell and measure it")
    cell.add_argument(
        "--check",
        action="store_true",
        required=True,
        help="print measured clearance, penetration, Pinocchio/MuJoCo agreement "
        "and friction reallocation",
    )
    cell.add_argument(
        "--robot",
        default="irb1200_5_09",
        choices=ROBOT_NAMES,
        help="the arm to build the cell on (default: irb1200_5_09, the paper's IRB 1200)",
    )
    cell.add_argument(
        "--export-xml", metavar="PATH", help="also write the cell as MuJoCo XML (MJCF) to PATH"
    )
    cell.set_defaults(func=cell_check)


def add_plan_and_diagram(sub) -> None:
    """The `plan` and `jamming-diagram` subcommands."""
    pl = sub.add_parser("plan", help="reciprocation parameters that satisfy Eq. 28-32")
    pl.add_argument("--clearance-mm", type=float, required=True, help="hole minus peg diameter, mm")
    pl.add_argument(
        "--axis-offset-mm",
        type=float,
        required=True,
        help="how far the peg's axis is off the twist's axis (d of Eq. 28), mm",
    )
    pl.add_argument(
        "--resonance-hz",
        type=float,
        required=True,
        help="the arm's lowest resonance at the tool (f_r of Eq. 30), Hz",
    )
    pl.add_argument(
        "--k-m",
        type=float,
        default=0.3,
        help="Eq. 28: the share of the clearance the offset may sweep in a stroke (default 0.3)",
    )
    pl.add_argument(
        "--k-i",
        type=float,
        default=0.3,
        help="Eq. 30: the stroke frequency's share of the resonance at most (default 0.3)",
    )
    pl.add_argument(
        "--k-f",
        type=float,
        default=0.7,
        help="Eq. 32: the force ratio R_Fz the twist must get down to, 0.7 = 70 %% of the "
        "linear push (default 0.7)",
    )
    pl.add_argument(
        "--radius-mm", type=float, default=15.0, help="the peg's radius, mm (default 15)"
    )
    pl.add_argument(
        "--speed-mm-s",
        type=float,
        default=1.0,
        help="insertion speed v_a, mm/s (default 1)",
    )
    pl.add_argument(
        "--r-over-h", type=float, default=None, help="the twist's r/h (default: Eq. 32's minimum)"
    )
    pl.add_argument(
        "--motion-step-mm", type=float, default=1.0, help="preferred stroke (clamped to the bounds)"
    )
    pl.add_argument("--json", action="store_true", help="print the plan as one JSON object")
    pl.set_defaults(func=plan_command)

    jd = sub.add_parser("jamming-diagram", help="Fig. 7 for linear and screw insertion")
    jd.add_argument("--mu", type=float, required=True, help="friction coefficient peg-hole")
    jd.add_argument(
        "--depth-mm", type=float, required=True, help="insertion depth of the diagram, mm"
    )
    jd.add_argument(
        "--r-over-h", type=float, required=True, help="the screw's r/h (0: linear insertion)"
    )
    jd.add_argument(
        "--radius-mm", type=float, default=15.0, help="the peg's radius, mm (default 15)"
    )
    jd.add_argument("--out", type=path, help="output folder (default runs/jamming_diagram)")
    jd.add_argument("--runs", nargs="*", help="run folders whose measured points to overlay")
    jd.add_argument(
        "--json",
        action="store_true",
        help="print the diagram's data as JSON (the figure is written either way)",
    )
    jd.set_defaults(func=jamming_diagram)
