"""Runs outside the model's validity say so: refused (unstable loop), invalid (penetration
beyond the converged contact's 3.5 um anywhere, no contact in the window) or warned (loop gain
>= 1); and comparisons never form R'_Fz from an invalid run."""

from __future__ import annotations

import json
import math

import numpy as np
import pytest

from conftest import SCENARIOS, one_line_error, run_cli
from screwbench import build_cell, load_scenario, run_scenario
from screwbench.control import loop_gain
from screwbench.experiments.clearance import Clearance
from screwbench.sim.summary import InsertionSummary, RunSummary
from screwbench.sim.validity import (
    PASS_THROUGH,
    UnstableLoopError,
    contact_threshold_n,
    insertion_validity,
    passed_through,
    penetration_limit_m,
)
from screwbench.studies.random_sweep import success_rates

TABLE5 = SCENARIOS / "table5.yaml"


def _gain_at(speed_mm_s: float) -> float:
    """The largest eigenvalue of K_e T / T_s K_tcp at `speed_mm_s` (docs/controller.md)."""
    s = load_scenario(TABLE5, [f"controller.insertion_speed_mm_s={speed_mm_s}"])
    return float(loop_gain(s.controller.gains(), build_cell(s.cell_config()).tcp_stiffness()).max())


def test_the_loop_gain_grows_with_the_speed():
    # T_s = 0.5 mm / v_a: the per-period gain is proportional to v_a.
    assert _gain_at(10) == pytest.approx(10 * _gain_at(1), rel=1e-9)
    assert _gain_at(1) < 0.5  # Table 5's operating point is far inside the stable region


def test_an_unstable_loop_is_refused_before_anything_runs(tmp_path):
    # Before: 100 mm/s gave "inserted", exit 0, loop gain 10.9, 12.5 um of penetration.
    with pytest.raises(UnstableLoopError) as err:
        run_scenario(load_scenario(TABLE5, ["controller.insertion_speed_mm_s=40"]))
    assert f"{_gain_at(40):.3g}" in err.value.problem and "admittance step" in err.value.problem
    out = tmp_path / "fast"
    line = one_line_error(
        run_cli(
            "run",
            str(TABLE5),
            "--set",
            "controller.insertion_speed_mm_s=20",
            "--out",
            str(out),
            cwd=tmp_path,
        )
    )
    assert "controller.insertion_speed_mm_s" in line and f"{_gain_at(20):.3g}" in line
    assert not out.exists()
    sweep = run_cli(
        "sweep",
        str(TABLE5),
        "--param",
        "controller.insertion_speed_mm_s=1,20",
        "--out",
        "sw",
        cwd=tmp_path,
    )
    assert "admittance loop gain" in one_line_error(sweep) and not (tmp_path / "sw").exists()


def test_a_loop_gain_above_one_is_a_warning():
    speed = 1.5 / _gain_at(1)  # a gain of 1.5
    s = run_scenario(load_scenario(TABLE5, [f"controller.insertion_speed_mm_s={speed}"])).summary
    assert 1.0 <= s.loop_gain_max < 2.0
    assert s.is_valid and any("loop gain" in w for w in s.warnings)


def _insertion(tree: dict) -> InsertionSummary:
    """An insertion's summary with these summary.json keys."""
    return RunSummary.from_json_dict({"status": "jammed", "reason": "", "scenario": {}, **tree})


def test_penetration_beyond_the_converged_contact_is_invalid_in_the_window_and_outside():
    base = {"mean_abs_force_window_n": 10.0, "window_samples": 500, "loop_gain_max": 0.2}
    # The limit is the converged contact's 3.5 um at any clearance, 1 um or 20 um.
    for clearance_m in (1e-6, 20e-6):
        inside = {**base, "max_penetration_mm": 4e-3, "max_penetration_window_mm": 4e-3}
        warnings, invalid = insertion_validity(
            _insertion(inside), radial_clearance_m=clearance_m, force_noise_std_n=0
        )
        assert invalid == [
            "penetration 4 um in the window > 3.5 um (the converged contact's limit, "
            "docs/contact_model.md)"
        ]
        assert not warnings
        shallow = {**base, "max_penetration_mm": 6e-4, "max_penetration_window_mm": 6e-4}
        assert insertion_validity(
            _insertion(shallow), radial_clearance_m=clearance_m, force_noise_std_n=0
        ) == (
            [],
            [],
        )
    outside = {
        **base,
        "max_penetration_mm": 5e-3,
        "max_penetration_window_mm": 1e-3,
        "max_penetration_depth_mm": 0.6,
    }
    warnings, invalid = insertion_validity(
        _insertion(outside), radial_clearance_m=20e-6, force_noise_std_n=0
    )
    assert passed_through(invalid) and not warnings
    assert "5 um into a wall at depth 0.60 mm" in invalid[0]


def test_a_peg_in_a_1_um_clearance_jams_within_the_converged_contact():
    # 0.002 mm of diametral clearance: 1 um of radial play; a loaded contact sinks below 1 um
    # (the converged contact), so the jam is a result, not a numerical artefact.
    s = run_scenario(load_scenario(TABLE5, ["cell.hole_diameter_mm=29.962"])).summary
    assert s.status == "jammed" and s.max_penetration_window_mm is None
    assert s.max_penetration_mm < 2e-3 and s.is_valid


def test_no_contact_in_the_window_is_invalid_and_never_a_ratio():
    free = [  # a hole on the axis: nothing drawn
        "misalignment.draw_tilt_deg=null",
        "misalignment.draw_offset_mm=null",
        "misalignment.draw_peg_offset_mm=null",
    ]
    lin = run_scenario(load_scenario(TABLE5, free)).summary
    scr = run_scenario(
        load_scenario(TABLE5, [*free, "controller.strategy=screw", "controller.r_over_h=1"])
    ).summary
    for s in (lin, scr):
        assert not s.is_valid and "no contact" in s.invalid_reasons[0]
        assert s.mean_abs_force_window_n < contact_threshold_n(
            0.05, s.window_samples, math.hypot(0.03, 0.002 * s.sim_time_s)
        )
    rows = Clearance().comparison_rows([lin, scr])
    assert [r["ratio_pct"] for r in rows] == [None, None]
    assert rows[1]["note"].startswith("n/a (no contact in the summary window")


def test_the_contact_threshold_is_the_noise_of_the_window_mean():
    # Pure noise: |F| of a sample is chi-distributed (3 dof), mean 1.596 sigma.
    sigma, n = 0.05, 500
    expected = sigma * (2 * math.sqrt(2 / math.pi) + 5 * math.sqrt(3 - 8 / math.pi) / math.sqrt(n))
    assert contact_threshold_n(sigma, n) == pytest.approx(expected)
    assert contact_threshold_n(0.0, n) == 0.05  # the floor without noise
    import numpy as np

    rng = np.random.default_rng(0)
    means = np.linalg.norm(rng.normal(0, sigma, (2000, n, 3)), axis=2).mean(axis=1)
    assert (means < contact_threshold_n(sigma, n)).mean() > 0.999  # noise alone stays below


def test_a_penetration_deeper_than_the_converged_contact_is_not_a_result():
    base = {"mean_abs_force_window_n": 10.0, "window_samples": 500, "loop_gain_max": 0.2}
    deep = {**base, "max_penetration_mm": 0.03, "max_penetration_depth_mm": 0.6}
    warnings, invalid = insertion_validity(
        _insertion(deep), radial_clearance_m=20e-6, force_noise_std_n=0
    )
    assert len(invalid) == 1 and invalid[0].startswith(PASS_THROUGH) and "0.60 mm" in invalid[0]
    assert passed_through(invalid)
    # The limit is the converged contact's 3.5 um whatever the clearance: 7.6 um outside the
    # window at a 10 um radial clearance (a stall a finer step inserts, issue 36) is not a
    # result, and no warning says the window was not affected.
    for clearance_m in (10e-6, 20e-6, 200e-6):
        stall = {**deep, "max_penetration_mm": 0.0076}
        warnings, invalid = insertion_validity(
            _insertion(stall), radial_clearance_m=clearance_m, force_noise_std_n=0
        )
        assert passed_through(invalid) and not warnings
    within = {**deep, "max_penetration_mm": 0.0034}
    assert insertion_validity(
        _insertion(within), radial_clearance_m=10e-6, force_noise_std_n=0
    ) == ([], [])
    # A period the error control could not bring within its trip is not a result either.
    unresolved = {**within, "unresolved_periods": 2}
    _, invalid = insertion_validity(
        _insertion(unresolved), radial_clearance_m=10e-6, force_noise_std_n=0
    )
    assert passed_through(invalid) and "2 control periods" in invalid[0]
    # Under error control, a contact deeper than the limit at rest under its load (a wedge's,
    # `cell.error_control`: settled) is the converged contact at that load: a result, said in
    # a warning; without error control nothing tells the two apart.
    wedge = {**deep, "max_penetration_mm": 0.0045, "unresolved_periods": 0, "loaded_periods": 7}
    warnings, invalid = insertion_validity(
        _insertion(wedge), radial_clearance_m=10e-6, force_noise_std_n=0
    )
    assert invalid == [] and len(warnings) == 1
    assert "4.5 um deep at depth 0.60 mm" in warnings[0] and "7 control periods" in warnings[0]
    _, invalid = insertion_validity(
        _insertion({**wedge, "unresolved_periods": 1}), radial_clearance_m=10e-6,
        force_noise_std_n=0,
    )  # fmt: skip
    assert passed_through(invalid)
    unjudged = {**wedge, "loaded_periods": 0}  # (under error control, a depth it did not judge)
    _, invalid = insertion_validity(
        _insertion(unjudged), radial_clearance_m=10e-6, force_noise_std_n=0
    )
    assert passed_through(invalid)
    # Runs whose contact passed through are left out of a success rate, and counted.
    rows = [
        {"variant": "linear", "t": 1.0, "status": "jammed", "depth_reached_mm": 2.0,
         "summary": json.dumps({"status": "jammed", "scenario": {}})},
        {"variant": "linear", "t": 1.0, "status": "aborted", "depth_reached_mm": 0.5,
         "summary": json.dumps({"status": "aborted", "scenario": {}, "valid": False,
                                "invalid_reasons": [f"{PASS_THROUGH}: ..."]})},
    ]  # fmt: skip
    (b,) = success_rates(rows, "t", np.array([0.5, 1.5]))["linear"]
    assert b["runs"] == 1 and b["passed_through"] == 1 and b["success_rate"] == 0


# A jam-study draw (scenarios/jam_rate.yaml: hole offset 0.35 mm, tilt 1.4 deg): at the 0.5 ms
# step without error control the chamfer crossing passes through; the error control
# (run.error_control, on by default) resolves it.
JAM_DRAW = [
    "controller.stiffness=[0.006,0.006,0.01,0.03,0.03,0.003]",
    "controller.strategy=linear",
    "misalignment.hole_tilt_deg=1.3966",
    "misalignment.hole_tilt_azimuth_deg=73.9203",
    "cell.friction=0.175392",
    "misalignment.hole_offset_mm=[0.0742506,-0.343473]",
    "run.depth_mm=3",
    "run.window_mm=[2,3]",
]
UNIFORM_STEP = "run.mouth_timestep_ms=null"
NO_CONTROL = "run.error_control=false"


def _jam_draw(*extra: str) -> InsertionSummary:
    return run_scenario(load_scenario(SCENARIOS / "table5.yaml", [*JAM_DRAW, *extra])).summary


def test_a_chamfer_crossing_that_passes_through_is_said_and_the_error_control_resolves_it():
    # (about 15 s) The mechanism (tools/probe_contact_dropout.py): the tip left the bore's
    # edge round by 0.3 um (mj_geomDistance), the next step carried the pressed peg, free,
    # 24 um into the edge, and the contacts it then made threw it through the wall.
    coarse = _jam_draw(NO_CONTROL)
    assert passed_through(coarse.invalid_reasons) and not coarse.is_valid
    assert "run.error_control" in " ".join(coarse.invalid_reasons)
    controlled = _jam_draw()
    assert not passed_through(controlled.invalid_reasons) and controlled.is_valid
    assert controlled.max_penetration_mm <= 1e3 * penetration_limit_m()
    assert controlled.refinement.refined_periods > 0
    assert controlled.refinement.unresolved_periods == 0
    lo, hi = controlled.refinement.refined_depth_range_mm
    assert -1.5 < lo <= hi < 3  # refined in the chamfer crossing, the run's 3 mm
    # (The fixed 0.125 ms mouth step of issue 24 resolves this draw with MuJoCo 4.1 but not 4.2,
    # whose wedge sinks 10 um at it: its contact keeps the coarse step's time constant.)


@pytest.mark.slow
def test_a_uniformly_finer_step_and_libccd_also_resolve_the_crossing():
    # (about 25 s) A uniform 0.125 ms step keeps it at 3.2 um (0.0625 ms: 1.7 um). A uniform
    # 0.25 ms step resolved it while its contact was 1.8 times Hertz's stiffness; at Hertz's
    # (`cell.row_factor`) it passes 7.7 um into the wall there.
    fine = _jam_draw(UNIFORM_STEP, NO_CONTROL, "run.timestep_ms=0.125")
    assert not passed_through(fine.invalid_reasons) and fine.max_penetration_mm < 0.005
    mpr = _jam_draw(UNIFORM_STEP, NO_CONTROL, "cell.contact.native_ccd=false")
    assert not passed_through(mpr.invalid_reasons) and mpr.max_penetration_mm < 0.005


def _robustness_draw(name: str, *extra: str) -> InsertionSummary:
    """A run of scenarios/robustness.yaml's draws (`random_jobs`' name: "linear_00029")."""
    from screwbench.studies.random_sweep import load_sweep_file, random_jobs

    (job,) = [j for j in random_jobs(load_sweep_file(SCENARIOS / "robustness.yaml"))
              if j.name == name]  # fmt: skip
    return run_scenario(load_scenario(TABLE5, [*job.overrides, *extra])).summary


FINE = ("run.error_control=false", "run.timestep_ms=0.125")


def test_a_jam_is_the_frictions_and_the_same_at_a_quarter_of_the_step():
    # (about 2 s) Draw 29 (5.2 um of radial clearance, mu 0.17, 0.77 mm/s) wedges at the mouth
    # and stops against the 100 N push. A jam is a result only if the step did not make it:
    # at a uniform 0.125 ms step (its contact's time constant a quarter of the default's) the
    # peg jams where the default's does.
    default = _robustness_draw("linear_00029")
    fine = _robustness_draw("linear_00029", *FINE)
    assert default.status == fine.status == "jammed"
    assert default.is_valid and fine.is_valid
    assert default.depth_reached_mm == pytest.approx(fine.depth_reached_mm, abs=0.2)


@pytest.mark.slow
def test_without_sticking_friction_a_finer_step_creeps_through_the_jam():
    # (about 8 s) The regularised friction creeps below saturation, at a speed that grows as
    # the contact's time constant shrinks (tests/cell/test_friction_probe.py): at 0.125 ms the
    # wedge of the test above lets the peg through, at 0.5 ms it still holds it.
    crept = _robustness_draw("linear_00029", *FINE, "cell.contact.noslip_iterations=0")
    assert crept.status == "inserted"
    held = _robustness_draw("linear_00029", "cell.contact.noslip_iterations=0")
    assert held.status == "jammed"


def test_a_wedge_is_decided_at_the_coarse_step_as_at_a_finer_step():
    # (about 6 s) Draw 7 at r/h 1 (6.75 um radial, mu 0.24, 1.7 mm/s, tilt 0.27 deg) stalls at
    # a wedge near 4 mm and goes in at the default step, as at a uniform 0.125 ms. While the
    # coarse step's contact carried 4.6 times Hertz's stiffness (before `cell.row_factor`) the
    # wedge held the peg at 0.5 ms and let it go at 0.25-0.0625 ms: the stall hold (its
    # periods at 62.5 us, `run.error_stall_halvings` 3) was what made it go in. With the hold
    # it still does, its stalled periods stepped at 62.5 us.
    coarse = _robustness_draw("screw_1_00007")
    assert coarse.refinement.stalled_periods > 0  # the wedge stalls it
    assert coarse.status == "inserted" and coarse.is_valid
    assert _robustness_draw("screw_1_00007", *FINE).status == "inserted"
    held = _robustness_draw("screw_1_00007", "run.error_stall_halvings=3")
    assert held.status == "inserted" and held.is_valid
    assert sum(held.refinement.periods_by_halvings[3:]) >= held.refinement.stalled_periods > 0
