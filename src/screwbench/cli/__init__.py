"""The `screwbench` command line: the entry (`main`, `console`) and its parser; one module per
command family (`run`: run, compare; `sweep`; `studies`: report, baseline, check; `tools`:
plan, jamming-diagram, cell), progress on stderr (`progress`) and stopping (`signals`).

Bad input (unknown robot, invalid parameter, unusable URDF) prints one line naming the
parameter and exits 2; nothing is written in that case. Ctrl-C or SIGTERM stops a command at
any moment with exit 130 (a sweep keeps its finished runs); a second one within
`signals.STOP_GRACE_S` is ignored while the first one's stop saves what is finished.
"""

from __future__ import annotations

import argparse
import signal
import sys
import warnings

from screwbench.cli import calibrate, run, signals, studies, sweep, tools
from screwbench.cli.parser import Parser
from screwbench.errors import EXIT_INTERRUPTED, STOP_SIGNALS, ScrewbenchError
from screwbench.version import __version__


def build_parser() -> argparse.ArgumentParser:
    parser = Parser(prog="screwbench", description=__doc__.splitlines()[0])
    parser.add_argument("--version", action="version", version=f"screwbench {__version__}")
    sub = parser.add_subparsers(dest="command", required=True)
    for add in (
        tools.add_cell,
        run.add,
        sweep.add,
        tools.add_plan_and_diagram,
        studies.add,
        calibrate.add,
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
    signals.stops.clear()
    handlers = {sig: signal.signal(sig, signals.note_stop) for sig in STOP_SIGNALS}
    try:
        # The simulation stack, with a stop only noted: the URDF loader's mesh library swallows
        # a KeyboardInterrupt raised while it imports, and that Ctrl-C would be lost.
        import screwbench.experiments  # noqa: F401

        for sig in STOP_SIGNALS:
            signal.signal(sig, signals.stop)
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
    if signals.stops:  # while the simulation stack was imported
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
