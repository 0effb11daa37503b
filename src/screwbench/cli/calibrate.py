"""`screwbench calibrate`: fit scenario keys to measured F/T logs (`calibration`)."""

from __future__ import annotations

import argparse
import sys
from pathlib import Path

from screwbench.cli.parser import count, path


def _window(text: str) -> tuple[float, float]:
    lo, colon, hi = text.partition(":")
    try:
        window = float(lo), float(hi)
    except ValueError:
        colon = ""
    if not colon or not 0 <= window[0] < window[1]:
        raise argparse.ArgumentTypeError(f"must be LO:HI in mm with 0 <= LO < HI, got {text!r}")
    return window


def _positive(text: str) -> float:
    try:
        value = float(text)
    except ValueError:
        value = -1.0
    if not value > 0:
        raise argparse.ArgumentTypeError(f"must be a number > 0, got {text!r}")
    return value


def calibrate(args: argparse.Namespace) -> int:
    from screwbench.calibration import calibrate as fit
    from screwbench.calibration.outputs import write_calibration

    def progress(line: str) -> None:
        print(f"  calibrate: {line}", file=sys.stderr, flush=True)

    result = fit(
        args.scenario,
        args.measured,
        fit=args.fit or None,
        fixed=args.set,
        out=Path(args.out),
        window_mm=args.window,
        bin_mm=args.bin_mm,
        workers=args.workers,
        max_evaluations=args.max_evaluations,
        progress=progress,
    )
    files = write_calibration(result, Path(args.out))
    print(f"{'key':<36} {'fitted':>10} {'95 % interval':>24}")
    for i, key in enumerate(result.keys):
        lo, hi = result.interval(i)
        note = "" if result.determined[i] else "  not determined by these logs"
        print(f"{key.name:<36} {result.values[i]:>10.5g} {f'{lo:.5g} - {hi:.5g}':>24}{note}")
    rms = ", ".join(f"{c} {v:.3g}" for c, v in result.residual_rms.items())
    print(f"  residual RMS of the bin means: {rms}")
    for reason in result.outside_validity:
        print(f"  WARNING: at the fitted values a run is outside the model's validity: {reason}")
    for line in result.warnings:
        print(f"  WARNING: {line}")
    print(
        f"  {result.evaluations} runs ({result.simulated} simulated, "
        f"{result.evaluations - result.simulated} reused), {result.iterations} iterations "
        f"({result.refreshes} with forward differences), "
        f"{result.wall_time_s:.0f} s; wrote {', '.join(str(f) for f in files)}"
    )
    return 0


def add(sub) -> None:
    """The `calibrate` subcommand."""
    cb = sub.add_parser(
        "calibrate", help="fit scenario keys (friction, fixture error, bias) to measured F/T logs"
    )
    cb.add_argument("scenario", help="the scenario the logs were taken in")
    cb.add_argument(
        "--measured",
        nargs="+",
        required=True,
        metavar="FILE",
        help="measured logs (CSV or Parquet; docs/calibration.md gives the format)",
    )
    cb.add_argument(
        "--fit",
        action="append",
        default=[],
        metavar="KEY[=LO:HI]",
        help="a key to fit, file units (repeatable; default: friction, its anisotropy, the "
        "hole's tilt, azimuth and offset, the force bias)",
    )
    cb.add_argument(
        "--set",
        action="append",
        default=[],
        metavar="KEY.PATH=VALUE",
        help="a value of the cell the fit keeps (what you know of it; repeatable)",
    )
    cb.add_argument("--out", type=path, required=True, help="the calibration folder")
    cb.add_argument(
        "--window", type=_window, default=None, metavar="LO:HI", help="depth range compared, mm"
    )
    cb.add_argument("--bin-mm", type=_positive, default=0.5, help="depth bin width (0.5 mm)")
    cb.add_argument("--workers", type=count, default=None, help="local processes")
    cb.add_argument(
        "--max-evaluations",
        type=count,
        default=25,
        help="each stage's residual evaluations at most (each a run of every log; the forward "
        "differences are not counted; a stage's own limit, 10 or 25, is kept if lower)",
    )
    cb.set_defaults(func=calibrate, resumable=True)
