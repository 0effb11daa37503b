"""`screwbench report` (the paper's Section V), `baseline` and `check` (a regression of R'_Fz
for CI)."""

from __future__ import annotations

import argparse
import sys
from pathlib import Path

from screwbench.cli.parser import add_yes, count, path
from screwbench.cli.progress import SweepMonitor, Throttle

RATIO = "R'_Fz %"  # the docs' name of the friction ratio, as table headers show it
WORKERS = "local processes (default: one per core; at most one per run)"  # as `sweep` says


def report(args: argparse.Namespace) -> int:
    from screwbench.errors import RunsFailedError
    from screwbench.report import build_report
    from screwbench.report.families import Plan

    out = Path(args.out) if args.out else Path("runs") / "report"
    done, throttle, tty = [0], Throttle(), sys.stderr.isatty()
    total = Plan.of(args.quick, args.repeats).runs

    def progress(name: str) -> None:
        done[0] += 1
        if tty:
            line = f"\r  {done[0]} of {total} runs: {name[:60]:<60}"
            print(line, end="", file=sys.stderr, flush=True)
        else:
            throttle.say(f"  report: {done[0]} of {total} runs done, the last {name}")

    try:
        path = build_report(
            out,
            quick=args.quick,
            workers=args.workers,
            progress=progress,
            repeats=args.repeats,
            yes=args.yes,
        )
    except RunsFailedError as exc:
        print(f"\nscrewbench report: {exc}", file=sys.stderr)
        return exc.exit_code
    if tty:
        print(file=sys.stderr)
    print(f"report: {path} and {out / 'report.md'} (figures in {out / 'figures'})")
    return 0


def baseline(args: argparse.Namespace) -> int:
    from screwbench.regression.baseline import record_baseline
    from screwbench.studies.grid import parse_grid

    monitor = SweepMonitor("baseline")
    content = record_baseline(
        args.scenario,
        parse_grid(args.param),
        repeats=args.repeats,
        workers=args.workers,
        out=args.out,
        tolerance_pct=args.tolerance_pct,
        tolerance_pp=args.tolerance_pp,
        monitor=monitor,
        yes=args.yes,
    )
    monitor.close()
    print(f"{'grid point':<40} {'linear F_z N':>12} {RATIO:>8} {'95 % interval':>15}")
    for p in content["points"]:
        ci = p["ci95_pct"]
        interval = f"{ci[0]:.2f}-{ci[1]:.2f}" if ci else "-"
        mean = f"{p['mean_pct']:.2f}" if p["mean_pct"] is not None else f"n/a ({p['reason']})"
        fz = f"{p['linear_fz_n']:.3f}" if p["linear_fz_n"] is not None else "-"
        print(f"{p['point']:<40} {fz:>12} {mean:>8} {interval:>15}")
    print(
        f"  a check will hold each seed's F_z within {content['tolerance_pct']:g} % and its "
        f"R'_Fz within {content['tolerance_pp']:g} pp (docs/ci_check.md)"
    )
    print(f"  baseline written to {args.out} ({len(content['runs'])} runs)")
    return 0


def check(args: argparse.Namespace) -> int:
    from screwbench.regression.check import check_baseline

    monitor = SweepMonitor("check")
    result = check_baseline(
        args.baseline,
        args.set,
        tolerance_pct=args.tolerance_pct,
        tolerance_pp=args.tolerance_pp,
        junit_xml=args.junit_xml,
        workers=args.workers,
        monitor=monitor,
    )
    monitor.close()
    if result.engine_change:
        if args.junit_xml:
            print(f"  JUnit XML written to {args.junit_xml}")
        print(
            f"screwbench: check: the baseline was recorded with another physics engine "
            f"({result.engine_change}): its numbers are not comparable, nothing was run; record "
            "it again with `screwbench baseline` (exit 3)",
            file=sys.stderr,
        )
        return result.exit_code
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


def _tolerance_flags(parser, pct_default: str, pp_default: str) -> None:
    """`--tolerance-pct` and `--tolerance-pp` (regression.baseline, docs/ci_check.md)."""
    parser.add_argument(
        "--tolerance-pct",
        type=float,
        default=None,
        metavar="PCT",
        help=f"how far each seed's linear and screw F_z may move, %% of its baseline value "
        f"({pct_default})",
    )
    parser.add_argument(
        "--tolerance-pp",
        type=float,
        default=None,
        metavar="PP",
        help=f"how far each seed's R'_Fz (its screw / its linear F_z) may move, in "
        f"percentage points ({pp_default})",
    )


def add(sub) -> None:
    """The `baseline`, `check` and `report` subcommands."""
    bl = sub.add_parser("baseline", help="record R'_Fz of a grid, for `screwbench check` in CI")
    bl.add_argument("scenario", help="a clearance-fit scenario YAML")
    bl.add_argument(
        "--param",
        action="append",
        default=[],
        metavar="KEY.PATH=V1,V2,...",
        help="a grid axis (controller.r_over_h: the screw points; 0, linear, is added)",
    )
    bl.add_argument(
        "--repeats",
        type=count,
        default=3,
        help="seeds per grid point, each drawing its fixture error (default 3)",
    )
    bl.add_argument("--workers", type=count, default=None, metavar="N", help=WORKERS)
    _tolerance_flags(bl, "default 1, kept in the baseline", "default 0.5, kept in the baseline")
    bl.add_argument("--out", type=path, required=True, help="the baseline file to write (JSON)")
    add_yes(bl)
    bl.set_defaults(func=baseline)

    ck = sub.add_parser("check", help="re-run a baseline; exit 1 if R'_Fz moved beyond tolerance")
    ck.add_argument("baseline", help="a file written by `screwbench baseline`")
    ck.add_argument(
        "--set",
        action="append",
        default=[],
        metavar="KEY.PATH=VALUE",
        help="override a value of every recorded run (repeatable)",
    )
    _tolerance_flags(ck, "default: the baseline's", "default: the baseline's")
    ck.add_argument("--junit-xml", metavar="FILE", help="also write a JUnit XML report")
    ck.add_argument("--workers", type=count, default=None, metavar="N", help=WORKERS)
    ck.set_defaults(func=check)

    rp = sub.add_parser("report", help="reproduce the paper's Section V and write a report")
    rp.add_argument("--quick", action="store_true", help="fewer repeats (13-24 min on 2 cores)")
    rp.add_argument(
        "--repeats",
        type=count,
        default=None,
        help="Table 5's repeats, each drawing its fixture error (default 100, --quick 10)",
    )
    rp.add_argument(
        "--out", type=path, help="output folder (default runs/report); finished runs are reused"
    )
    rp.add_argument("--workers", type=count, default=None, metavar="N", help=WORKERS)
    add_yes(rp)
    rp.set_defaults(func=report, resumable=True)
