"""The `screwbench` command line.

Argparse and printing only: the work is done by the package.

Bad input (unknown robot, invalid parameter, unusable URDF) prints one line naming the
parameter and exits 2; nothing is written in that case. Ctrl-C or SIGTERM stops a command at
any moment with exit 130 (a sweep keeps its finished runs); a second one within
`STOP_GRACE_S` is ignored while the first one's stop saves what is finished.
"""

from __future__ import annotations

import argparse
import math
import signal
import sys
import time
import warnings
from pathlib import Path

import numpy as np

from screwbench.errors import (
    EXIT_INTERRUPTED,
    EXIT_USAGE,
    STOP_SIGNALS,
    ConfigError,
    ScrewbenchError,
)

PROGRESS_EVERY_S = 5.0  # progress lines on stderr when it is not a terminal


def _cell_check(args: argparse.Namespace) -> int:
    import mujoco

    from screwbench.cell import CellConfig, build_cell, probe
    from screwbench.cell.build import MJCF_SIGNATURE
    from screwbench.outputs.folders import file_target, write_file
    from screwbench.sim.friction_probe import screw_slide
    from screwbench.sim.validity import penetration_limit_m

    if args.export_xml:
        file_target(Path(args.export_xml), "--export-xml", ours=MJCF_SIGNATURE)
    cell = build_cell(CellConfig(robot=args.robot))
    cfg = cell.config
    if args.export_xml:
        write_file(Path(args.export_xml), cell.spec.to_xml())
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
        f"(limit {penetration_limit_m(cfg.radial_clearance_m) * um:.1f} um)"
    )
    K_now, K_before = cell.tcp_stiffness(), probe.legacy_tcp_stiffness(cell)
    diag = lambda K: ", ".join(f"{v:.3g}" for v in np.diag(K))  # noqa: E731
    print(
        "  K_tcp diagonal (x, y, z N/m; rx, ry, rz N m/rad, tool frame):\n"
        f"    joints + sensor + gripper in series: {diag(K_now)}\n"
        f"    before (20 Hz servos, rigid tool):   {diag(K_before)}"
    )
    modes = probe.chain_modes_hz(cell)
    print(
        f"  modes of the arm and tool (mass-scaled, docs/contact_model.md): "
        f"{modes.min():.1f} .. {modes.max():.1f} Hz"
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


def _progress_bar(total: float, desc: str, unit: str = "%"):
    """A tqdm bar on a terminal, nothing otherwise."""
    if not sys.stderr.isatty():
        return None
    from tqdm import tqdm

    fmt = "{l_bar}{bar}| {n:.0f}/{total:.0f}" + ("%" if unit == "%" else " {postfix}")
    return tqdm(total=total, desc=desc, unit=unit, bar_format=fmt)


class _Throttle:
    """Says a progress line on stderr at most every `PROGRESS_EVERY_S` (for logs and pipes)."""

    def __init__(self) -> None:
        self.last = -math.inf

    def say(self, line: str, force: bool = False) -> None:
        now = time.monotonic()
        if force or now - self.last >= PROGRESS_EVERY_S:
            self.last = now
            print(line, file=sys.stderr, flush=True)


def _run(args: argparse.Namespace) -> int:
    from screwbench.experiments import experiment_of, run_scenario
    from screwbench.outputs.folders import check_folder
    from screwbench.outputs.run_folder import DEFAULT_WRITERS, WITHOUT_RERUN, write_run
    from screwbench.scenario import load_scenario

    scenario = load_scenario(args.scenario, args.set)
    out = Path(args.out) if args.out else Path("runs") / scenario.name
    check_folder(out, "run")  # before anything is simulated
    bar, throttle = _progress_bar(100, scenario.name), _Throttle()

    def progress(fraction: float) -> None:
        if bar is not None:
            bar.update(100 * fraction - bar.n)
        else:
            throttle.say(f"  {scenario.name}: {100 * fraction:.0f} % of the target depth")

    result = run_scenario(scenario, progress)
    if bar is not None:
        bar.close()
    files = write_run(result, out, WITHOUT_RERUN if args.no_rerun else DEFAULT_WRITERS)
    s = result.summary
    line = experiment_of(scenario).result_line(scenario, s)
    print(f"{scenario.name}: {s['status']} ({s['reason']}); {line}")
    print(f"  outputs in {out}/: {', '.join(files)}")
    for reason in s["invalid_reasons"]:
        print(f"screwbench: warning: not a valid result: {reason}", file=sys.stderr)
    for warning in s["warnings"][len(s["invalid_reasons"]) :]:
        print(f"screwbench: warning: {warning}", file=sys.stderr)
    return 1 if s["status"] == "aborted" else 0


def _compare(args: argparse.Namespace) -> int:
    from screwbench.outputs.folders import check_folder, claim_folder
    from screwbench.studies.compare import load_run, write_comparison

    seen: set[Path] = set()
    for p in args.runs:
        if Path(p).resolve() in seen:
            raise ConfigError("compare", f"{p}: run folder given twice")
        seen.add(Path(p).resolve())
    runs = [load_run(Path(p)) for p in args.runs]
    out = Path(args.out) if args.out else Path("runs") / "comparison"
    check_folder(out, "comparison")
    comparison = write_comparison(runs, claim_folder(out, "comparison"))
    print(comparison.text)
    print(f"  written to {out}/: {', '.join(comparison.files)}")
    return 0


class _SweepMonitor:
    """A sweep's progress on stderr: its plan, a bar on a terminal, otherwise a line every
    few seconds; reused runs are counted ("[40/40], 22 reused")."""

    def __init__(self, label: str = "sweep") -> None:
        self.label, self.done, self.total, self.reused = label, 0, 0, 0
        self.bar, self.throttle = None, _Throttle()

    def planned(self, plan) -> None:
        self.total, self.reused, self.done = plan.total, plan.reused, plan.reused
        print(f"{self.label}: {plan.describe()}", file=sys.stderr, flush=True)
        self.bar = _progress_bar(plan.total, self.label, unit="run")
        if self.bar is not None:
            self.bar.update(self.done)

    def finished(self, row) -> None:
        self.done += 1
        line = f"  [{self.done}/{self.total}] {row['name']}: {row['status']}"
        if self.bar is not None:
            self.bar.update(1)
        else:
            self.throttle.say(line, force=self.done == self.total)

    def event(self, message: str) -> None:
        print(f"{self.label}: {message}", file=sys.stderr, flush=True)

    def close(self) -> None:
        if self.bar is not None:
            self.bar.close()
        reused = f", {self.reused} reused" if self.reused else ""
        print(f"{self.label}: [{self.done}/{self.total}] done{reused}", file=sys.stderr)


def _is_sweep_file(path: str) -> bool:
    import yaml

    from screwbench.scenario import load_yaml

    try:
        tree = load_yaml(Path(path).read_text())
    except (OSError, yaml.YAMLError):
        return False
    return isinstance(tree, dict) and ("random" in tree or "samples" in tree)


def _random_sweep(args: argparse.Namespace) -> int:
    from screwbench.studies.random_sweep import run_sweep_file

    out = Path(args.out) if args.out else Path("runs") / f"{Path(args.scenario).stem}_sweep"
    monitor = _SweepMonitor()
    result = run_sweep_file(
        args.scenario,
        out,
        workers=args.workers,
        scheduler=args.scheduler,
        dask_local=args.dask_local,
        monitor=monitor,
    )
    monitor.close()
    if result.rates is not None:
        print(f"success rate by {result.key}:")
        for variant, bins in result.rates.items():
            cells = ", ".join(
                f"[{b['lo']:.3g}, {b['hi']:.3g}): {b['success_rate']:.0%} of {b['runs']}"
                f" ({b['ci95'][0]:.0%}-{b['ci95'][1]:.0%})"
                for b in bins
            )
            print(f"  {variant:8s} {cells}")
    print(f"  results: {', '.join(f'{out}/{f}' for f in result.files)}")
    return 0


def _sweep(args: argparse.Namespace) -> int:
    from screwbench.outputs.run_folder import DEFAULT_WRITERS, WITHOUT_RERUN
    from screwbench.scenario import load_scenario
    from screwbench.studies.grid import parse_grid, run_grid

    if _is_sweep_file(args.scenario):
        if args.param:
            raise ScrewbenchError(f"{args.scenario}: a sweep file takes no --param")
        return _random_sweep(args)
    if not args.param:
        raise ScrewbenchError(f"{args.scenario}: a scenario needs at least one --param")
    scenario = load_scenario(args.scenario)
    grid = parse_grid(args.param)
    out = Path(args.out) if args.out else Path("runs") / f"{scenario.name}_sweep"
    monitor = _SweepMonitor()
    comparison = run_grid(
        Path(args.scenario),
        grid,
        out,
        repeats=args.repeats,
        workers=args.workers,
        writers=DEFAULT_WRITERS if args.rerun else WITHOUT_RERUN,
        monitor=monitor,
        scheduler=args.scheduler,
        dask_local=args.dask_local,
    )
    monitor.close()
    print(comparison.text)
    print(f"  table and figures in {out}/: {', '.join(comparison.files)}")
    runs = sorted(p for p in (out / "runs").iterdir() if p.is_dir() and not p.name.startswith("."))
    if runs:
        written = ", ".join(sorted(p.name for p in runs[0].iterdir() if p.name[0] != "."))
        print(f"  per run in {out}/runs/<run>/: {written}")
    return 0


def _plan(args: argparse.Namespace) -> int:
    from screwbench.errors import ConfigError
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
    import json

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


def _jamming_diagram(args: argparse.Namespace) -> int:
    import json

    from screwbench.jamming_diagram import diagram_data, plot_diagram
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
        point = load_run(Path(run)).summary.get("jamming_point")
        if point is None:
            raise ScrewbenchError(f"{run}: the run never reached its depth window (no point)")
        depth = point["depth_from_mouth_mm"]
        if abs(depth - args.depth_mm) > 0.1 * args.depth_mm:
            print(
                f"screwbench: warning: {run}: measured at l = {depth:.1f} mm below the mouth; "
                f"the diagram is for l = {args.depth_mm:g} mm (--depth-mm), not that run's",
                file=sys.stderr,
            )
        points.append((Path(run).name, point["fx_over_fz"], point["my_over_rfz"]))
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


def _report(args: argparse.Namespace) -> int:
    from screwbench.errors import RunsFailedError
    from screwbench.studies.report import build_report

    out = Path(args.out) if args.out else Path("runs") / "report"
    done, throttle, tty = [0], _Throttle(), sys.stderr.isatty()

    def progress(name: str) -> None:
        done[0] += 1
        if tty:
            print(f"\r  {done[0]} runs: {name[:60]:<60}", end="", file=sys.stderr, flush=True)
        else:
            throttle.say(f"  report: {done[0]} runs done, the last {name}")

    try:
        path = build_report(
            out, quick=args.quick, workers=args.workers, progress=progress, repeats=args.repeats
        )
    except RunsFailedError as exc:
        print(f"\nscrewbench report: {exc}", file=sys.stderr)
        return exc.exit_code
    if tty:
        print(file=sys.stderr)
    print(f"report: {path} and {out / 'report.md'} (figures in {out / 'figures'})")
    return 0


def _baseline(args: argparse.Namespace) -> int:
    from screwbench.studies.baseline import record_baseline
    from screwbench.studies.grid import parse_grid

    monitor = _SweepMonitor("baseline")
    content = record_baseline(
        args.scenario,
        parse_grid(args.param),
        repeats=args.repeats,
        workers=args.workers,
        out=args.out,
        tolerance_pp=args.tolerance_pp,
        monitor=monitor,
    )
    monitor.close()
    print(
        f"{'grid point':<40} {'linear F_z N':>12} {'R_Fz %':>8} {'95 % interval':>15} {'tol pp':>6}"
    )
    for p in content["points"]:
        ci = p["ci95_pct"]
        interval = f"{ci[0]:.2f}-{ci[1]:.2f}" if ci else "-"
        mean = f"{p['mean_pct']:.2f}" if p["mean_pct"] is not None else f"n/a ({p['reason']})"
        fz = f"{p['linear_fz_n']:.3f}" if p["linear_fz_n"] is not None else "-"
        print(f"{p['point']:<40} {fz:>12} {mean:>8} {interval:>15} {p['tolerance_pp']:>6.2f}")
    print(f"  baseline written to {args.out} ({len(content['runs'])} runs)")
    return 0


def _check(args: argparse.Namespace) -> int:
    from screwbench.studies.baseline import check_baseline

    monitor = _SweepMonitor("check")
    result = check_baseline(
        args.baseline,
        args.set,
        tolerance_pp=args.tolerance_pp,
        junit_xml=args.junit_xml,
        workers=args.workers,
        monitor=monitor,
    )
    monitor.close()
    print(result.table())
    for note in result.notes:
        print(f"  since the baseline: {note}")
    if args.junit_xml:
        print(f"  JUnit XML written to {args.junit_xml}")
    failed = [p for p in result.points if not p.passed]
    verdict = f"{len(failed)} of {len(result.points)} grid points failed" if failed else "passed"
    print(f"check {verdict} in {result.wall_time_s:.0f} s")
    for p in failed:
        print(f"screwbench: check failed: {p.reason}", file=sys.stderr)
    return result.exit_code


# --- the parser ----------------------------------------------------------------------------


class _Parser(argparse.ArgumentParser):
    """argparse with one-line errors naming the flag (exit 2), like every other bad input."""

    def error(self, message: str):
        print(f"{self.prog}: {message}", file=sys.stderr)
        sys.exit(EXIT_USAGE)


def _count(text: str) -> int:
    """An integer >= 1 (for --workers, --repeats, --dask-local)."""
    try:
        value = int(text)
    except ValueError:
        raise argparse.ArgumentTypeError(f"must be an integer >= 1, got {text!r}") from None
    if value < 1:
        raise argparse.ArgumentTypeError(f"must be an integer >= 1, got {value}")
    return value


def _add_cell(sub) -> None:
    from screwbench.robots import ROBOT_NAMES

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


def _add_run_and_compare(sub) -> None:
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


def _add_sweep(sub) -> None:
    sw = sub.add_parser("sweep", help="run a scenario over a parameter grid in parallel")
    sw.add_argument("scenario", help="a scenario YAML (with --param) or a sweep YAML (random)")
    sw.add_argument(
        "--param",
        action="append",
        default=[],
        metavar="KEY.PATH=V1,V2,...",
        help="a grid axis; controller.r_over_h=0 means the linear strategy",
    )
    sw.add_argument("--repeats", type=_count, default=1)
    sw.add_argument("--out", help="output folder (default runs/<name>_sweep)")
    sw.add_argument("--rerun", action="store_true", help="also write run.rrd per run")
    where = sw.add_mutually_exclusive_group()
    where.add_argument("--workers", type=_count, default=None, help="local processes")
    where.add_argument("--scheduler", metavar="tcp://HOST:PORT", help="run on a Dask cluster")
    where.add_argument(
        "--dask-local", type=_count, metavar="N", help="start a local Dask cluster of N workers"
    )
    sw.set_defaults(func=_sweep, resumable=True)


def _add_plan_and_diagram(sub) -> None:
    pl = sub.add_parser("plan", help="reciprocation parameters that satisfy Eq. 28-32")
    pl.add_argument("--clearance-mm", type=float, required=True, help="hole minus peg diameter")
    pl.add_argument("--axis-offset-mm", type=float, required=True)
    pl.add_argument("--resonance-hz", type=float, required=True)
    pl.add_argument("--k-m", type=float, default=0.3)
    pl.add_argument("--k-i", type=float, default=0.3)
    pl.add_argument("--k-f", type=float, default=0.7)
    pl.add_argument("--radius-mm", type=float, default=15.0)
    pl.add_argument("--speed-mm-s", type=float, default=1.0)
    pl.add_argument("--r-over-h", type=float, default=None, help="default: Eq. 32's minimum")
    pl.add_argument(
        "--motion-step-mm", type=float, default=1.0, help="preferred stroke (clamped to the bounds)"
    )
    pl.add_argument("--json", action="store_true")
    pl.set_defaults(func=_plan)

    jd = sub.add_parser("jamming-diagram", help="Fig. 7 for linear and screw insertion")
    jd.add_argument("--mu", type=float, required=True)
    jd.add_argument("--depth-mm", type=float, required=True)
    jd.add_argument("--r-over-h", type=float, required=True)
    jd.add_argument("--radius-mm", type=float, default=15.0)
    jd.add_argument("--out", help="output folder (default runs/jamming_diagram)")
    jd.add_argument("--runs", nargs="*", help="run folders whose measured points to overlay")
    jd.add_argument("--json", action="store_true")
    jd.set_defaults(func=_jamming_diagram)


def _add_baseline_and_check(sub) -> None:
    bl = sub.add_parser("baseline", help="record R'_Fz of a grid, for `screwbench check` in CI")
    bl.add_argument("scenario", help="a clearance-fit scenario YAML")
    bl.add_argument(
        "--param",
        action="append",
        default=[],
        metavar="KEY.PATH=V1,V2,...",
        help="a grid axis (controller.r_over_h: the screw points; 0, linear, is added)",
    )
    bl.add_argument("--repeats", type=_count, default=3)
    bl.add_argument("--workers", type=_count, default=None)
    bl.add_argument("--tolerance-pp", type=float, default=None, help="default: from the scatter")
    bl.add_argument("--out", required=True, help="the baseline file to write (JSON)")
    bl.set_defaults(func=_baseline)

    ck = sub.add_parser("check", help="re-run a baseline; exit 1 if R'_Fz moved beyond tolerance")
    ck.add_argument("baseline", help="a file written by `screwbench baseline`")
    ck.add_argument(
        "--set",
        action="append",
        default=[],
        metavar="KEY.PATH=VALUE",
        help="override a value of every recorded run (repeatable)",
    )
    ck.add_argument("--tolerance-pp", type=float, default=None, help="default: the baseline's")
    ck.add_argument("--junit-xml", metavar="FILE", help="also write a JUnit XML report")
    ck.add_argument("--workers", type=_count, default=None)
    ck.set_defaults(func=_check)


def _add_report(sub) -> None:
    rp = sub.add_parser("report", help="reproduce the paper's Section V and write a report")
    rp.add_argument("--quick", action="store_true", help="fewer repeats (about 2 min on 2 cores)")
    rp.add_argument(
        "--repeats",
        type=_count,
        default=None,
        help="Table 5's repeats, each drawing its fixture error (default 100, --quick 10)",
    )
    rp.add_argument("--out", help="output folder (default runs/report); finished runs are reused")
    rp.add_argument("--workers", type=_count, default=None)
    rp.set_defaults(func=_report, resumable=True)


def build_parser() -> argparse.ArgumentParser:
    from screwbench import __version__

    parser = _Parser(prog="screwbench", description=__doc__.splitlines()[0])
    parser.add_argument("--version", action="version", version=f"screwbench {__version__}")
    sub = parser.add_subparsers(dest="command", required=True)
    for add in (
        _add_cell,
        _add_run_and_compare,
        _add_sweep,
        _add_plan_and_diagram,
        _add_baseline_and_check,
        _add_report,
    ):
        add(sub)
    return parser


def main(argv: list[str] | None = None) -> int:
    """Entry point of `screwbench`; returns the exit code."""
    args = build_parser().parse_args(argv)
    shown: set[str] = set()

    def show_once(message, *_args, **_kwargs) -> None:  # a sweep validates many similar runs
        if str(message) not in shown:
            shown.add(str(message))
            print(f"screwbench: warning: {message}", file=sys.stderr)

    shown_before, warnings.showwarning = warnings.showwarning, show_once
    _stops.clear()
    handlers = {sig: signal.signal(sig, _note_stop) for sig in STOP_SIGNALS}
    try:
        # The simulation stack, with a stop only noted: the URDF loader's mesh library swallows
        # a KeyboardInterrupt raised while it imports, and that Ctrl-C would be lost.
        import screwbench.experiments  # noqa: F401

        for sig in STOP_SIGNALS:
            signal.signal(sig, _stop)
        return _call(args)
    finally:
        warnings.showwarning = shown_before
        for sig, handler in handlers.items():
            signal.signal(sig, handler)


def console() -> None:
    """The `screwbench` program: `main`, then exit with its code. After a stop, further ones
    are ignored while the process exits (a second Ctrl-C must not turn exit 130 into a
    KeyboardInterrupt at shutdown)."""
    code = main()
    if code == EXIT_INTERRUPTED:
        for sig in STOP_SIGNALS:
            signal.signal(sig, signal.SIG_IGN)
    sys.exit(code)


def _call(args: argparse.Namespace) -> int:
    """Run the command; errors, interrupts and a closed pipe as exit codes."""
    if _stops:  # while the simulation stack was imported
        print("screwbench: interrupted; nothing was written", file=sys.stderr)
        return EXIT_INTERRUPTED
    try:
        return args.func(args)
    except ScrewbenchError as exc:
        print(f"screwbench: {exc}", file=sys.stderr)
        return exc.exit_code
    except KeyboardInterrupt:  # outside a sweep's loop: nothing half-written is left behind
        if getattr(args, "resumable", False):
            kept = "run the same command to resume (finished runs are reused)"
        else:
            kept = "nothing was written"
        print(f"screwbench: interrupted; {kept}", file=sys.stderr)
        return EXIT_INTERRUPTED
    except BrokenPipeError:  # output piped into `head` and the like
        sys.stderr.close()
        return 0


STOP_GRACE_S = 5.0  # a second stop this soon after the first is ignored (module docstring)
_stops: list[float] = []  # when this command was asked to stop (time.monotonic)


def _note_stop(signum, frame) -> None:
    _stops.append(time.monotonic())


def _stop(signum, frame) -> None:
    """Ctrl-C or SIGTERM: stop. One within `STOP_GRACE_S` of the last is ignored: a second
    Ctrl-C must not cut short the saving of finished work the first one started, and a later
    one still stops a command that something swallowed the first KeyboardInterrupt of."""
    now = time.monotonic()
    if _stops and now - _stops[-1] < STOP_GRACE_S:
        return
    _stops.append(now)
    raise KeyboardInterrupt


if __name__ == "__main__":
    console()
