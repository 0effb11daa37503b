"""The clearance fit (`experiments.clearance`, Section V.C): Table 5 and the Fig. 19 speed study
(the full-length ones slow: pytest -m slow), and the axis offset of Eq. 26-28."""

from __future__ import annotations

import json
import math
import warnings

import pytest

from conftest import SCENARIOS
from screwbench import paper, run_scenario, theory
from screwbench.planner import check, plan
from screwbench.scenario import load_scenario
from screwbench.scenario.planning import plan_inputs
from screwbench.sim.summary import RunSummary
from screwbench.studies.grid import run_grid

SCENARIO = SCENARIOS / "table5.yaml"
R_OVER_H = [0.6, 1.0, 1.5, 2.0]
SPEEDS = [0.5, 1.0, 2.0]

slow = pytest.mark.slow  # every test but the last two: full-length studies

# The linear F_z's band, from numbers that are not this model's output for these seeds: Table 5's
# -11.12 N, to which the admittance step is calibrated (the mean of 100 drawn repeats, see
# scenarios/table5.yaml), +- twice the standard error of a 5-repeat mean. The repeats scatter
# with their drawn tilt: the report's 95 % band of a 10-repeat mean is [-11.85, -8.27] N
# (docs/experiments.md, section 4), so one repeat's sd is 1.79 / 1.96 x sqrt(10) = 2.89 N and a
# 5-repeat mean's standard error 1.29 N: the band is -11.12 +- 2.58 N. A linear F_z 50 % larger
# or smaller (F_z = -mu sum N: a friction 50 % off) leaves it from anywhere within one standard
# error of -11.12 N (-9.83 x 1.5 = -14.7, -12.41 x 0.5 = -6.2); a 20 % one is for the next check.
LINEAR_FZ_N = paper.TABLE5_LINEAR_FZ_N
LINEAR_FZ_SD_N = 0.5 * (11.85 - 8.27) / 1.96 * math.sqrt(10)
LINEAR_FZ_BAND_N = 2.0 * LINEAR_FZ_SD_N / math.sqrt(5)
# Coulomb's law on the wedge: a linear insertion slides along the axis on contacts whose normals
# are radial (the 0.1-0.3 deg tilt puts 0.2-0.5 % of N along it), so its window F_z is
# -mu sum N with mu = 0.15, the declared Al/Al friction of Table 5 (docs/cell_parameters.md);
# 3 % for that tilt and the sensor's per-run bias. A friction 10 % off fails it.
TABLE5_FRICTION = 0.15
COULOMB_TOLERANCE = 0.03


def _coulomb_ratio(summary):
    """-F_z / (mu sum N) over the window of a linear run: 1 for Coulomb's sliding friction."""
    return -summary.mean_fz_window_n / (TABLE5_FRICTION * summary.mean_contact_normal_window_n)


@pytest.fixture(scope="module")
def study(tmp_path_factory):
    """5 repeats of linear and the four r/h at each speed: comparison rows and summaries."""
    out = tmp_path_factory.mktemp("speeds")
    grid = {"controller.insertion_speed_mm_s": SPEEDS, "controller.r_over_h": [0, *R_OVER_H]}
    rows = run_grid(SCENARIO, grid, out, repeats=5, workers=2).rows
    summaries = [
        RunSummary.from_json_dict(json.loads(p.read_text()))
        for p in (out / "runs").glob("*/summary.json")
    ]
    return {(r["insertion_speed_mm_s"], r["r_over_h"]): r for r in rows}, summaries


@slow
def test_every_run_inserts_without_warnings_or_deep_penetration(study):
    _, summaries = study
    assert len(summaries) == 5 * 5 * len(SPEEDS)
    for s in summaries:
        assert s.status == "inserted", s.reason
        assert s.depth_reached_mm >= 30.0
        assert s.is_valid and s.max_penetration_window_mm < 2e-3  # the validity limit


@slow
@pytest.mark.parametrize("speed", SPEEDS)
def test_reduction_follows_eq9_at_every_speed(study, speed):
    rows, _ = study
    for k in R_OVER_H:
        assert abs(rows[speed, k]["diff_pp"]) <= 3.0, rows[speed, k]


@slow
def test_linear_force_is_the_papers_and_coulombs_and_speed_is_achieved(study):
    """The 5-repeat mean linear F_z is Table 5's within twice its standard error (at every
    speed: K_e per mm of insertion, the same wedge force), and every linear run's F_z is
    -mu sum N (`LINEAR_FZ_BAND_N`, `COULOMB_TOLERANCE`: from the paper, the report's documented
    seed scatter and Coulomb's law, not from this test's output)."""
    rows, summaries = study
    for speed in SPEEDS:
        fz = rows[speed, 0.0]["mean_fz_window_n"]
        assert abs(fz - LINEAR_FZ_N) <= LINEAR_FZ_BAND_N, (speed, fz)
    linear = [s for s in summaries if s.scenario["controller"]["strategy"] == "linear"]
    assert len(linear) == 5 * len(SPEEDS)
    for s in linear:
        assert _coulomb_ratio(s) == pytest.approx(1.0, abs=COULOMB_TOLERANCE), s.scenario["run"]
    for s in summaries:
        v = s.scenario["controller"]["insertion_speed_mm_s"]
        assert s.insertion_speed_mm_s == pytest.approx(v, rel=0.01)


@slow
@pytest.mark.parametrize("speed", SPEEDS)
def test_lateral_forces_of_screw_runs_stay_near_linear(study, speed):
    """Fig. 19-20: "the differences in F_x, F_y, M_x, M_y, M_z between the two motion strategies
    are small", while F_z falls. Measured over drawn azimuths: the screw's mean |F_x|, |F_y| rise
    from about 0.2 N (linear) to 0.3-0.4 N at r/h 2, a few per cent of the F_z it removes."""
    rows, _ = study
    linear = rows[speed, 0.0]
    for k in R_OVER_H:
        fz_removed = rows[speed, k]["mean_fz_window_n"] - linear["mean_fz_window_n"]
        assert fz_removed > 1.0, (k, fz_removed)
        for key in ("mean_abs_fx_window_n", "mean_abs_fy_window_n"):
            change = abs(rows[speed, k][key] - linear[key])
            assert change < 0.15 * fz_removed, (k, key, change, fz_removed)
            assert rows[speed, k][key] < 0.1 * abs(linear["mean_fz_window_n"]), (k, key)


@slow
def test_ten_seeded_repeats_reproduce_table5(tmp_path):
    """Table 5 as the paper measured it: 10 repeats per r/h, each its own draw; the ratio of
    the F_z means within 3 pp of Eq. 9, and each repeat's own screw/linear ratio (the same draw)
    within a few pp of it."""
    grid = {"controller.r_over_h": [0, *R_OVER_H]}
    rows = run_grid(SCENARIO, grid, tmp_path, repeats=10, workers=2).rows
    assert all(r["runs"] == 10 and r["statuses"] == ["inserted"] for r in rows)
    for r in rows[1:]:
        assert abs(r["diff_pp"]) <= 3.0, r
    fz = {}
    for p in (tmp_path / "runs").glob("*/summary.json"):
        s = RunSummary.from_json_dict(json.loads(p.read_text()))
        c = s.scenario["controller"]
        k = 0.0 if c["strategy"] == "linear" else c["r_over_h"]
        fz[k, s.scenario["run"]["seed"]] = s.mean_fz_window_n
    for k in R_OVER_H:
        paired = [100 * fz[k, i] / fz[0.0, i] for i in range(10)]
        assert max(paired) - min(paired) < 10.0, (k, paired)


TABLE5 = SCENARIOS / "table5.yaml"
# r/h 4 at 2 mm/s slides at 8.2 mm/s: beyond what 2 ms steps hold in contact (at 2 ms the
# sliding contacts lift, N drops by a third and R' reads 18 % for Eq. 9's 24 %); 1 ms does.
BASE = [
    "controller.insertion_speed_mm_s=2",
    "misalignment.peg_offset_mm=[0.1,0]",
    "run.timestep_ms=1",
]
K = 4.0


def _lateral(summary):
    return math.hypot(summary.mean_abs_fx_window_n, summary.mean_abs_fy_window_n)


@pytest.fixture(scope="module")
def runs():
    inputs = plan_inputs(load_scenario(TABLE5, BASE), r_over_h=K)
    chosen = plan(inputs)
    assert chosen.feasible
    screw = [*BASE, "controller.strategy=screw", f"controller.r_over_h={K}"]
    continuous = [*screw, "controller.motion_step_mm=200"]  # never reverses within 30 mm
    stroke = [*screw, f"controller.motion_step_mm={chosen.motion_step_mm}"]
    out = {"plan": chosen, "inputs": inputs}
    centred = [*stroke, "misalignment.peg_offset_mm=[0,0]"]
    cases = (("linear", BASE), ("continuous", continuous), ("stroke", stroke), ("centred", centred))
    for name, overrides in cases:
        with warnings.catch_warnings(record=True) as caught:
            warnings.simplefilter("always")
            scenario = load_scenario(TABLE5, overrides)
        out[f"{name}_warnings"] = [str(w.message) for w in caught]
        out[name] = run_scenario(scenario).summary
    return out


@slow
def test_the_continuous_screw_violates_eq28_and_the_stroke_does_not(runs):
    inputs = runs["inputs"]
    turned = 30e-3 * K / 0.01498  # rad over the insertion
    assert turned > math.pi
    assert theory.max_radial_variation(inputs.axis_offset_m, turned) > inputs.clearance_m
    assert check(inputs, K, 0.2)  # the continuous run's parameters: Eq. 28 violated
    assert check(inputs, K, runs["plan"].motion_step_mm * 1e-3) == []
    assert any("Eq. 28" in w for w in runs["continuous_warnings"])  # the scenario said so
    assert runs["stroke_warnings"] == []


@slow
def test_continuous_screw_raises_the_lateral_force_the_stroke_inserts(runs):
    for name in ("linear", "continuous", "stroke", "centred"):
        assert runs[name]["status"] == "inserted", name
    # The offset orbits the peg axis by 2 d sin(theta / 2) (Eq. 27): 12 um for the planner's
    # stroke, inside the 20 um clearance, but the stiff arm pushes even that against the wall
    # (K_tcp ~2e5 N/m with the tilt free); the continuous screw's 0.2 mm orbit is chased by
    # the lateral admittance. Measured over 22-28 mm: centred stroke 0.57 N, stroke 2.05 N,
    # continuous 2.38 N (before the compliance chain: stroke 1.00 N, continuous 2.12 N).
    centred, stroke = _lateral(runs["centred"]), _lateral(runs["stroke"])
    assert _lateral(runs["continuous"]) > stroke > 2 * centred
    ratio = runs["stroke"]["mean_fz_window_n"] / runs["linear"]["mean_fz_window_n"]
    # measured 26.7 % against 24.3 %: 0.9 mm strokes reverse every 0.45 s, and the friction
    # model's lag at reversals (docs/contact_model.md) costs ~3 pp; 4 pp is the bound here
    assert ratio == pytest.approx(theory.axial_force_ratio(K), abs=0.04)


def test_a_row_with_many_left_out_runs_keeps_a_short_note():
    """250 repeats, 90 without contact in the window (each reason with its own numbers): the
    note counts them per kind instead of listing 90 reasons."""
    from screwbench.experiments import EXPERIMENTS

    def summary(seed, fz, valid=True):
        return RunSummary.from_json_dict({
            "scenario": {"controller": {"strategy": "linear", "r_over_h": 1.0,
                                        "insertion_speed_mm_s": 1.0}, "run": {"seed": seed}},
            "insertion_speed_mm_s": 1.0, "status": "inserted", "valid": valid,
            "invalid_reasons": [] if valid else [f"no contact: mean |F| {0.01 * seed:.3g} N"],
            "mean_fz_window_n": fz, "mean_abs_fx_window_n": 0.1, "mean_abs_fy_window_n": 0.1,
            "warnings": [],
        })  # fmt: skip

    members = [summary(i, -1.0 - 0.001 * i, valid=i >= 90) for i in range(250)]
    rows = EXPERIMENTS.get("clearance").comparison_rows(members)
    note = rows[0]["note"]
    assert note.startswith("90 of 250 runs left out (90 runs: no contact: mean |F| ")
    assert len(note) < 200, note


def test_a_linear_insertions_force_is_coulomb_friction_on_the_wedges_normal_load():
    """One linear Table 5 run (seed 0, to the window's end): F_z over 22-28 mm is -mu sum N
    with Table 5's declared mu = 0.15 within 3 % (`COULOMB_TOLERANCE`), and it is of Table 5's
    -11.12 N within three sd of one drawn repeat (`LINEAR_FZ_SD_N`)."""
    s = run_scenario(load_scenario(TABLE5, ["run.depth_mm=28"])).summary
    assert s.status == "inserted" and s.is_valid, s.reason
    assert _coulomb_ratio(s) == pytest.approx(1.0, abs=COULOMB_TOLERANCE)
    assert abs(s.mean_fz_window_n - LINEAR_FZ_N) <= 3 * LINEAR_FZ_SD_N
