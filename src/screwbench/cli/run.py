"""`screwbench run` (one scenario headless) and `screwbench compare` (run folders side by side)."""

from __future__ import annotations

import argparse
import sys
from pathlib import Path
from typing import TYPE_CHECKING

from screwbench.cli.parser import (
    add_recording,
    add_without,
    path,
    run_folder_writers,
    scenario_file,
)
from screwbench.cli.progress import Throttle, progress_bar
from screwbench.errors import ConfigError

if TYPE_CHECKING:
    from screwbench.scenario import Scenario
    from screwbench.sim.summary import RunSummary


def run(args: argparse.Namespace) -> int:
    from screwbench.experiments import run_scenario
    from screwbench.outputs.folders import check_folder
    from screwbench.outputs.run_folder import write_run
    from screwbench.scenario import load_scenario

    scenario = load_scenario(args.scenario, args.set)
    # The outputs asked for (`--without`, `--recording`) and the folder: before anything is
    # simulated.
    writers = run_folder_writers(args.without, args.recording)
    out = Path(args.out) if args.out else Path("runs") / scenario.name
    check_folder(out, "run")
    if args.no_rerun:
        print(
            "screwbench: warning: --no-rerun is no longer needed (run writes the rerun "
            "recording, run.rrd, only with --recording); --no-rerun will go",
            file=sys.stderr,
        )
    bar, throttle = progress_bar(100, scenario.name), Throttle()

    def progress(fraction: float) -> None:
        if bar is not None:
            bar.update(100 * fraction - bar.n)
        else:
            throttle.say(f"  {scenario.name}: {100 * fraction:.0f} % of the target depth")

    result = run_scenario(scenario, progress)
    if bar is not None:
        bar.close()
    files = write_run(result, out, writers)
    s = result.summary
    print(f"{scenario.name}: {s.status} ({s.reason}); {result_line(scenario, s)}")
    print(f"  outputs in {out}/: {', '.join(files)}")
    for reason in s.invalid_reasons:
        print(f"screwbench: warning: not a valid result: {reason}", file=sys.stderr)
    for warning in s.warnings[len(s.invalid_reasons) :]:
        print(f"screwbench: warning: {warning}", file=sys.stderr)
    return 1 if s.status == "aborted" else 0


def result_line(scenario: Scenario, summary: RunSummary) -> str:
    """The numbers `run` prints for a run (`Experiment.result_line`); a run that ended before
    its measurement window (aborted, jammed) measured nothing, and says so, after its status
    and reason (not "mean F_z in 22-28 mm = - N")."""
    from screwbench.experiments import experiment_of
    from screwbench.sim.summary import InsertionSummary

    if isinstance(summary, InsertionSummary) and summary.window_samples == 0:
        lo, hi = scenario.run.window_mm
        depth = summary.depth_reached_mm
        reached = f"depth {depth:.2f} mm, " if depth is not None else ""
        return f"{reached}no window reached ({lo:g}-{hi:g} mm): nothing measured"
    return experiment_of(scenario).result_line(scenario, summary)


def compare(args: argparse.Namespace) -> int:
    from screwbench.outputs.folders import check_folder, claim_folder
    from screwbench.studies.compare import check_comparable, load_run, write_comparison

    seen: set[Path] = set()
    for p in args.runs:
        if Path(p).resolve() in seen:
            raise ConfigError("compare", f"{p}: run folder given twice")
        seen.add(Path(p).resolve())
    runs = [load_run(Path(p)) for p in args.runs]
    check_comparable(runs)  # before the output folder is claimed: a refusal writes nothing
    out = Path(args.out) if args.out else Path("runs") / "comparison"
    check_folder(out, "comparison")
    comparison = write_comparison(runs, claim_folder(out, "comparison"))
    print(comparison.text)
    print(f"  written to {out}/: {', '.join(comparison.files)}")
    return 0


def add(sub) -> None:
    """The `run` and `compare` subcommands."""
    p = sub.add_parser("run", help="run a scenario headless")
    p.add_argument("scenario", type=scenario_file, help="scenario YAML file")
    p.add_argument("--out", type=path, help="output folder (default runs/<name>)")
    p.add_argument(
        "--set",
        action="append",
        default=[],
        metavar="KEY.PATH=VALUE",
        help="override a scenario value (repeatable)",
    )
    add_recording(p)
    # Their old meaning (skip run.rrd) is now the default: accepted, and do nothing.
    p.add_argument("--no-recording", action="store_true", help=argparse.SUPPRESS)
    p.add_argument("--no-rerun", action="store_true", help=argparse.SUPPRESS)
    add_without(p)
    p.set_defaults(func=run)

    c = sub.add_parser("compare", help="compare runs: R'_Fz against theory and paper")
    c.add_argument("runs", nargs="+", help="run folders")
    c.add_argument("--out", type=path, help="output folder (default runs/comparison)")
    c.set_defaults(func=compare)
