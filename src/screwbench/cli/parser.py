"""The command line's argument parser: one-line errors naming the flag (exit 2), the values its
flags take (`count`, `path`, `scenario_file`) and the flags several commands share (`add_yes`,
`add_without`, `add_recording`, and `run_folder_writers`, what the last two ask for)."""

from __future__ import annotations

import argparse
import sys
from pathlib import Path

from screwbench.errors import EXIT_USAGE


class Parser(argparse.ArgumentParser):
    """argparse with one-line errors naming the flag (exit 2), like every other bad input."""

    def error(self, message: str):
        print(f"{self.prog}: {message}", file=sys.stderr)
        sys.exit(EXIT_USAGE)


def count(text: str) -> int:
    """An integer >= 1 (for --workers, --repeats, --dask-local)."""
    try:
        value = int(text)
    except ValueError:
        raise argparse.ArgumentTypeError(f"must be an integer >= 1, got {text!r}") from None
    if value < 1:
        raise argparse.ArgumentTypeError(f"must be an integer >= 1, got {value}")
    return value


def path(text: str) -> str:
    """A path that is not empty (for --out: "" would silently mean the default folder)."""
    if not text.strip():
        raise argparse.ArgumentTypeError("must not be empty (leave the flag out for the default)")
    return text


def scenario_file(text: str) -> str:
    """A scenario (or sweep) YAML argument that is not a folder (a folder would otherwise be
    reported "not found" after the loader looked it up)."""
    if text.strip() and Path(text).expanduser().is_dir():
        raise argparse.ArgumentTypeError(
            f"{text} is a folder; give a YAML file (e.g. scenarios/table5.yaml)"
        )
    return text


def add_yes(parser: argparse.ArgumentParser) -> None:
    """`--yes`: run a study above the size it runs without asking (`jobs.size.MAX_RUNS`)."""
    parser.add_argument(
        "--yes", action="store_true", help="run a study of more than 20000 runs without asking"
    )


def add_without(parser: argparse.ArgumentParser) -> None:
    """`--without NAME`: leave an output of the run folders out (every registered writer of
    `outputs.run_folder.WRITERS` runs unless named here)."""
    parser.add_argument(
        "--without",
        action="append",
        default=[],
        metavar="OUTPUT",
        help="leave this output of each run folder out (summary, timeseries, figures, rerun; "
        "repeatable)",
    )


RECORDING_HELP = "also write the rerun recording, run.rrd, in each run folder (off by default)"


def add_recording(parser: argparse.ArgumentParser) -> None:
    """`--recording`: write the rerun recording (run.rrd), which `run` and `sweep` leave out
    unless asked for (`run_folder_writers`)."""
    parser.add_argument("--recording", action="store_true", help=RECORDING_HELP)


def run_folder_writers(without: list[str], recording: bool) -> tuple[str, ...]:
    """The outputs of each run folder a command asks for: every registered writer
    (`outputs.run_folder.WRITERS`) but those named by `--without`, and the rerun recording
    only with `recording`. Checked before anything is simulated.

    Raises:
        ConfigError: an unknown output name (naming `--without` and the closest name).
    """
    from screwbench.outputs.run_folder import writers_without

    writers = writers_without(without, "--without")  # the names the user typed, under the flag
    return writers if recording else tuple(w for w in writers if w != "rerun")
