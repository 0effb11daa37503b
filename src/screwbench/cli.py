"""The `screwbench` command line.

Bad input (unknown robot, invalid parameter, unusable URDF) prints one line naming the
parameter and exits 2; nothing is written in that case.
"""

from __future__ import annotations

import argparse
import math
import sys
from pathlib import Path

import numpy as np

from screwbench.errors import ScrewbenchError


def _cell_check(args: argparse.Namespace) -> int:
    import mujoco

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


def _progress_bar(total: float, desc: str):
    """A tqdm bar on a terminal, nothing otherwise."""
    if not sys.stderr.isatty():
        return None
    from tqdm import tqdm

    return tqdm(total=total, desc=desc, unit="%", bar_format="{l_bar}{bar}| {n:.0f}/{total:.0f}%")


def _run(args: argparse.Namespace) -> int:
    from screwbench.recorder import write_run
    from screwbench.scenario import load_scenario
    from screwbench.simulation import run_scenario

    scenario = load_scenario(args.scenario, args.set)
    out = Path(args.out) if args.out else Path("runs") / scenario.name
    bar = _progress_bar(100, scenario.name)

    def progress(fraction: float) -> None:
        if bar is not None:
            bar.update(100 * fraction - bar.n)

    result = run_scenario(scenario, progress)
    if bar is not None:
        bar.close()
    write_run(result, out, rerun=not args.no_rerun)
    s = result.summary
    fz = s["mean_fz_window_n"]
    print(
        f"{scenario.name}: {s['status']} ({s['reason']}); depth {s['depth_reached_mm']:.2f} mm, "
        f"mean F_z in {scenario.run.window_mm[0]:g}-{scenario.run.window_mm[1]:g} mm = "
        f"{'-' if fz is None else f'{fz:.3f} N'}, {s['realtime_factor']:.1f}x realtime"
    )
    print(
        f"  outputs in {out}/: summary.json, timeseries.csv, fz_vs_depth.png"
        + ("" if args.no_rerun else ", run.rrd")
    )
    return 1 if s["status"] == "aborted" else 0


def _compare(args: argparse.Namespace) -> int:
    from screwbench.analysis import format_table, load_run, write_comparison

    runs = [load_run(Path(p)) for p in args.runs]
    out = Path(args.out) if args.out else Path("runs") / "comparison"
    rows = write_comparison(runs, out)
    print(format_table(rows))
    print(f"  written to {out}/: comparison.json, comparison.csv, fz_overlay.png")
    return 0


def _sweep(args: argparse.Namespace) -> int:
    from screwbench.analysis import format_table, parse_grid, sweep
    from screwbench.scenario import load_scenario

    scenario = load_scenario(args.scenario)
    grid = parse_grid(args.param)
    out = Path(args.out) if args.out else Path("runs") / f"{scenario.name}_sweep"
    n_runs = args.repeats * int(np.prod([len(v) for v in grid.values()]))
    bar = _progress_bar(n_runs, "sweep") if n_runs else None
    done = []

    def progress(name: str, status: str) -> None:
        done.append(name)
        if bar is not None:
            bar.update(1)
        else:
            print(f"  [{len(done)}/{n_runs}] {name}: {status}", flush=True)

    rows = sweep(
        Path(args.scenario),
        grid,
        out,
        args.repeats,
        args.workers,
        rerun=args.rerun,
        progress=progress,
    )
    if bar is not None:
        bar.close()
    print(format_table(rows))
    per_run = "summary.json, timeseries.csv, fz_vs_depth.png" + (", run.rrd" if args.rerun else "")
    print(f"  table: {out}/comparison.json, {out}/comparison.csv")
    print(f"  F_z overlay: {out}/fz_overlay.png; per run in {out}/runs/<run>/: {per_run}")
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

    run = sub.add_parser("run", help="run a scenario headless")
    run.add_argument("scenario", help="scenario YAML file")
    run.add_argument("--out", help="output folder (default runs/<name>)")
    run.add_argument(
        "--set",
        action="append",
        default=[],
        metavar="KEY.PATH=VALUE",
        help="override a scenario value (repeatable)",
    )
    run.add_argument("--no-rerun", action="store_true", help="skip the rerun recording")
    run.set_defaults(func=_run)

    compare = sub.add_parser("compare", help="compare runs: R'_Fz against theory and paper")
    compare.add_argument("runs", nargs="+", help="run folders")
    compare.add_argument("--out", help="output folder (default runs/comparison)")
    compare.set_defaults(func=_compare)

    sw = sub.add_parser("sweep", help="run a scenario over a parameter grid in parallel")
    sw.add_argument("scenario")
    sw.add_argument(
        "--param",
        action="append",
        required=True,
        metavar="KEY.PATH=V1,V2,...",
        help="a grid axis; controller.r_over_h=0 means the linear strategy",
    )
    sw.add_argument("--repeats", type=int, default=1)
    sw.add_argument("--workers", type=int, default=None)
    sw.add_argument("--out", help="output folder (default runs/<name>_sweep)")
    sw.add_argument("--rerun", action="store_true", help="also write run.rrd per run")
    sw.set_defaults(func=_sweep)
    return parser


def main(argv: list[str] | None = None) -> int:
    """Entry point of `screwbench`; returns the exit code."""
    args = build_parser().parse_args(argv)
    try:
        return args.func(args)
    except ScrewbenchError as exc:
        print(f"screwbench: {exc}", file=sys.stderr)
        return 2
    except BrokenPipeError:  # output piped into `head` and the like
        sys.stderr.close()
        return 0


if __name__ == "__main__":
    sys.exit(main())
