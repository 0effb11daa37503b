"""Every flag of `report`, `baseline` and `check` says what it does in `--help`, and the
tolerances' defaults the help names are the ones a baseline records."""

from __future__ import annotations

import argparse

import pytest

from conftest import run_cli


def _subcommand(name: str) -> argparse.ArgumentParser:
    from screwbench.cli import build_parser

    (sub,) = (a for a in build_parser()._actions if isinstance(a, argparse._SubParsersAction))
    return sub.choices[name]


@pytest.mark.parametrize("command", ["report", "baseline", "check"])
def test_every_flag_has_help_text(command):
    silent = [
        "/".join(action.option_strings) or action.dest
        for action in _subcommand(command)._actions
        if not action.help
    ]
    assert silent == [], f"{command}: no help text for {silent}"


def test_the_tolerances_help_names_the_defaults(tmp_path):
    from screwbench.regression.baseline import TOLERANCE_PCT, TOLERANCE_PP

    result = run_cli("baseline", "--help", cwd=tmp_path)
    text = " ".join(result.stdout.split())  # argparse wraps at the terminal width
    assert f"% of its baseline value (default {TOLERANCE_PCT:g}, kept in the baseline)" in text
    assert f"percentage points (default {TOLERANCE_PP:g}, kept in the baseline)" in text
