"""A repeat's screw run is divided by the same repeat's linear run, never by another's."""

from __future__ import annotations

import pytest

from screwbench.experiments.base import has_window_fz, paired_by_seed
from screwbench.sim.summary import InsertionSummary, RunSummary


def _summary(seed: int, fz: float | None, valid: bool = True) -> InsertionSummary:
    tree = {"status": "inserted", "reason": "", "scenario": {"run": {"seed": seed}},
            "mean_fz_window_n": fz, "valid": valid}  # fmt: skip
    return RunSummary.from_json_dict(tree)


def test_only_repeats_usable_in_both_strategies_are_paired_in_seed_order():
    linear = [_summary(2, -10.0), _summary(0, -11.0), _summary(1, -12.0), _summary(3, 0.0)]
    screw = [
        _summary(1, -9.0),
        _summary(0, -8.0),
        _summary(2, -7.0, valid=False),  # outside the model's validity: no ratio
        _summary(3, -5.0),  # its linear run has F_z 0: no ratio
        _summary(4, -6.0),  # no linear run with this seed
    ]
    pairs = paired_by_seed(screw, linear)
    assert [(lin.scenario["run"]["seed"], scr.scenario["run"]["seed"]) for lin, scr in pairs] == [
        (0, 0),
        (1, 1),
    ]
    ratios = [scr.mean_fz_window_n / lin.mean_fz_window_n for lin, scr in pairs]
    assert ratios == pytest.approx([8 / 11, 9 / 12])


def test_a_run_that_never_reached_the_window_has_no_window_fz():
    assert has_window_fz(_summary(0, -1.0))
    assert not has_window_fz(_summary(0, None))
    assert not has_window_fz(_summary(0, -1.0, valid=False))
