"""summary.json as `sim.summary.RunSummary`: the same keys in the same order as the dict it
replaced, a round trip through JSON that gives the equal record, and older files that load."""

from __future__ import annotations

import json

import numpy as np
import pytest

from screwbench.sim.result import COLUMNS, DEPTH, DTHZ, FZ, TIME, Q
from screwbench.sim.summary import (
    InsertionSummary,
    PointContactSummary,
    Refinement,
    RunChecks,
    RunSummary,
    summarize_insertion,
)

SCENARIO = {"experiment": "clearance", "controller": {"strategy": "screw"}, "run": {"seed": 3}}

# The keys of an insertion's summary.json, in the order the writer always wrote them.
INSERTION_KEYS = [
    "status", "reason", "depth_reached_mm", "mean_fz_window_n", "mean_abs_fx_window_n",
    "mean_abs_fy_window_n", "mean_abs_mz_window_nm", "mean_contact_normal_window_n",
    "mean_abs_force_window_n", "window_samples", "max_abs_force_n", "max_force_chamfer_n",
    "max_abs_mz_nm", "grip_slip_deg", "max_abs_grip_slip_deg", "max_penetration_mm",
    "max_penetration_depth_mm", "max_penetration_window_mm", "mean_fz_window_turning_pos_n",
    "mean_fz_window_turning_neg_n", "reversing_share", "mean_fz_window_not_reversing_n",
    "insertion_speed_mm_s", "sim_time_s", "wall_time_s", "realtime_factor", "loop_gain_max",
    "jamming_point", "hole_pose_error", "hole_diameter_mm", "peg_diameter_mm", "scenario",
    "mj_step_time_s", "periods_repeated", "mj_steps", "refined_periods", "tripped_periods",
    "periods_by_halvings", "refined_depth_range_mm", "unresolved_periods", "stalled_periods",
    "loaded_periods",
    "fa_n", "mujoco_warnings", "valid", "warnings", "invalid_reasons", "notes", "fingerprint",
    "versions",
]  # fmt: skip


def _table(n: int = 200) -> np.ndarray:
    """A run that descends 0-20 mm at 1 mm/s under a turning peg with F_z ~ -5 N."""
    rng = np.random.default_rng(0)
    table = rng.normal(0.0, 0.1, (n, len(COLUMNS)))
    table[:, TIME] = np.linspace(0.0, 20.0, n)
    table[:, DEPTH] = np.linspace(0.0, 20.0, n)
    table[:, FZ] = -5.0 + rng.normal(0.0, 0.1, n)
    table[:, Q][:, 5] = np.sin(table[:, TIME])
    table[:, DTHZ] = np.cos(table[:, TIME])
    return table


def _full_summary() -> InsertionSummary:
    summary = summarize_insertion(
        status="inserted",
        reason="reached 20 mm",
        table=_table(),
        window_mm=(5.0, 15.0),
        wall_s=2.0,
        gain_eigs=np.array([0.2, 0.5]),
        peg_radius_m=0.015,
        chamfer_depth_m=0.001,
        scenario=SCENARIO,
    )
    import dataclasses

    summary = dataclasses.replace(
        summary,
        hole_pose_error={"hole_tilt_azimuth_deg": 12.5},
        hole_diameter_mm=30.0,
        peg_diameter_mm=29.96,
        mj_step_time_s=0.5,
        periods_repeated=1,
        mj_steps=4000,
        refinement=Refinement(
            refined_periods=3,
            tripped_periods=1,
            periods_by_halvings=(10, 2, 1),
            refined_depth_range_mm=(4.5, 6.0),
            unresolved_periods=0,
        ),
    )
    checks = RunChecks(
        mujoco_warnings=(),
        valid=False,
        warnings=("penetration 3 um",),
        invalid_reasons=("penetration 3 um",),
        notes=("a note",),
        fingerprint={"cell": "abc"},
        versions={"screwbench": "1"},
    )
    return summary.with_extra({"fa_n": 12.0}).with_checks(checks)


def test_an_insertion_summary_writes_the_files_keys_in_their_order():
    assert list(_full_summary().to_json_dict()) == INSERTION_KEYS


def test_a_summary_round_trips_through_json():
    summary = _full_summary()
    loaded = RunSummary.from_json_dict(json.loads(json.dumps(summary.to_json_dict())))
    assert isinstance(loaded, InsertionSummary)
    assert loaded == summary
    assert loaded.extra == {"fa_n": 12.0}
    assert not loaded.is_valid and loaded.invalid_reasons == ("penetration 3 um",)


def test_an_old_summary_loads_its_unknown_keys_kept_and_its_missing_ones_none():
    old = {  # a summary.json of an older version: no reversal or refinement keys, one unknown
        "status": "jammed",
        "reason": "no progress",
        "depth_reached_mm": 3.5,
        "mean_fz_window_n": None,
        "window_samples": 0,
        "max_abs_force_n": 40.0,
        "retired_key": [1, 2],
        "sim_time_s": 8.0,
        "wall_time_s": 4.0,
        "realtime_factor": 2.0,
        "jamming_point": None,
        "scenario": SCENARIO,
        "valid": True,
        "warnings": [],
        "invalid_reasons": [],
    }
    loaded = RunSummary.from_json_dict(old)
    assert isinstance(loaded, InsertionSummary)
    assert loaded.depth_reached_mm == 3.5 and loaded.reversing_share is None
    assert loaded.refinement is None
    assert loaded.checks is not None and loaded.checks.versions == {}
    assert loaded.extra == {"retired_key": [1, 2]}
    assert loaded.to_json_dict()["retired_key"] == [1, 2]
    assert loaded.is_valid


def test_a_summary_without_scenario_or_status_is_refused():
    with pytest.raises(ValueError, match="no scenario or status"):
        RunSummary.from_json_dict({"status": "inserted"})


def test_extra_keys_may_not_shadow_fields():
    with pytest.raises(ValueError, match=r"\['mean_fz_window_n'\]"):
        _full_summary().with_extra({"mean_fz_window_n": 1.0})


def test_a_point_contact_summary_keeps_its_experiment_key_and_leaves_out_unmeasured_ones():
    summary = PointContactSummary(
        status="aborted",
        reason="protective stop",
        beta0_deg=0.5,
        k=1.0,
        k_theory=1.0,
        mu_a_theory=0.1,
        mu_t_theory=0.1,
        scenario={**SCENARIO, "experiment": "point_contact"},
    )
    tree = summary.to_json_dict()
    assert list(tree)[:4] == ["status", "reason", "experiment", "beta0_deg"]
    assert "theta0_deg" not in tree and tree["mu_a"] is None
    assert RunSummary.from_json_dict(json.loads(json.dumps(tree))) == summary
