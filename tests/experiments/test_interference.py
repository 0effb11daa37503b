"""Interference fit with an elastic peg (Eq. 33-39, Tables 3-4): the lumped elastic bore and
the f_a, M_t and h'_W it gives under position control with the reciprocating screw."""

from __future__ import annotations

import math

import mujoco
import numpy as np
import pytest

from conftest import SCENARIOS
from screwbench import paper, run_scenario, theory
from screwbench.cell import build_cell
from screwbench.cell.probe import place_tool
from screwbench.cell.run_state import RunState
from screwbench.experiments.interference import (
    NORMAL_SCATTER_LIMIT,
    interference_area,
    measured_at,
)
from screwbench.scenario import load_scenario

STRAIGHT = SCENARIOS / "interference_straight.yaml"
TAPER = SCENARIOS / "interference_taper.yaml"
TABLE3 = [0.3, 0.6, 1.0, 2.0, 4.0]


def test_the_taper_scenarios_interference_area_matches_numerical_integration():
    scenario = load_scenario(TAPER)
    depth = 0.016
    u = np.linspace(0.0, depth, 400001)
    r = 14.5e-3 + (17e-3 - 14.5e-3) * u / 0.040
    numeric = np.trapezoid(np.clip(r - 15e-3, 0.0, None), u)
    assert interference_area(scenario, depth) == pytest.approx(numeric, rel=1e-6)


def test_patch_stiffness_gives_the_lame_pressure():
    """K delta / A of one patch is Eq. 33/38's contact pressure."""
    cfg = load_scenario(STRAIGHT).cell_config()
    elastic, r_h, delta = cfg.fixture_section, 0.5 * cfg.hole_diameter_m, 0.15e-3
    area = 2 * math.pi * r_h * elastic.ring_pitch_m / elastic.patches_per_ring
    E_e = theory.effective_modulus_elastic_peg(elastic.modulus_pa, elastic.poisson_ratio)
    assert elastic.patch_stiffness_n_m * delta / area == pytest.approx(
        theory.contact_pressure(delta, r_h, E_e), rel=1e-12
    )
    assert elastic.modulus_pa == pytest.approx(theory.shore_a_to_youngs_modulus(65))


def test_static_squeeze_equals_the_winkler_integral():
    """A peg held still at 10 mm: the patches' normal forces sum to 2 pi E_e integral(delta)."""
    scenario = load_scenario(STRAIGHT)
    cell = build_cell(scenario.cell_config())
    run = RunState(cell)
    data = run.data
    place_tool(run, cell.T_world_tool_at_depth(0.010))
    for _ in range(250):
        mujoco.mj_step(cell.model, data)
    force, total = np.zeros(6), 0.0
    for i in range(data.ncon):
        mujoco.mj_contactForce(cell.model, data, i, force)
        total += force[0]
    fit = scenario.section
    E_e = theory.effective_modulus_elastic_peg(fit.bore.modulus_pa, fit.bore.poisson_ratio)
    # The sum over 1 mm rings approximates the integral: a few % on a 10 mm engagement.
    assert total == pytest.approx(2 * math.pi * E_e * interference_area(scenario, 0.010), rel=0.05)


def _patch_contacts(step_ms, extra=()):
    """The peg held still at 10 mm for 0.125 s: per loaded patch contact, its normal force and
    its penetration (MuJoCo's, from the solver)."""
    over = [f"run.timestep_ms={step_ms}", "run.mouth_timestep_ms=null", *extra]
    cell = build_cell(load_scenario(STRAIGHT, over).cell_config())
    run = RunState(cell)
    data = run.data
    place_tool(run, cell.T_world_tool_at_depth(0.010))
    for _ in range(int(round(0.125 / (step_ms * 1e-3)))):
        mujoco.mj_step(cell.model, data)
    force, rows = np.zeros(6), []
    for i in range(data.ncon):
        mujoco.mj_contactForce(cell.model, data, i, force)
        if data.contact[i].dist < 0:
            rows.append((force[0], -data.contact[i].dist))
    return np.array(rows).T


def test_a_patch_contact_keeps_its_stiffness_when_the_time_step_shrinks():
    """Each patch's contact stiffness (force over penetration, ~0.7 N a patch) is the bore's
    `contact_stiffness_n_m` within 20 % at 0.5 and 0.125 ms, and moves by less than 15 %
    between them; the earlier impedance fixed in metres moved it by 1.8x."""
    nominal = load_scenario(STRAIGHT).section.bore.contact_stiffness_n_m
    stiffness = {}
    for old in (False, True):
        extra = ["interference.solimp=[0.5,0.95,1e-5,0.5,2]"] if old else []
        for step_ms in (0.5, 0.125):
            force, depth = _patch_contacts(step_ms, extra)
            assert len(force) > 100
            stiffness[old, step_ms] = np.median(force / depth)
    for step_ms in (0.5, 0.125):
        assert stiffness[False, step_ms] == pytest.approx(nominal, rel=0.2)
    assert stiffness[False, 0.125] / stiffness[False, 0.5] < 1.15
    assert stiffness[True, 0.125] / stiffness[True, 0.5] > 1.5


def test_normal_scatter_is_the_load_about_its_trend_in_depth():
    """A load that follows the depth (a taper's grows as the square of the engaged
    interference) scatters 0; a +-s square wave on it scatters s / mean."""
    from screwbench.experiments.interference import normal_scatter

    depth = np.linspace(0.014, 0.016, 200)
    trend = 100.0 * ((depth - 0.010) / 0.004) ** 2  # 100 -> 225 N, engaged from 10 mm
    assert normal_scatter(depth, trend) == pytest.approx(0.0, abs=1e-12)
    wave = np.where(np.arange(200) % 2 == 0, 5.0, -5.0)
    assert normal_scatter(depth, trend + wave) == pytest.approx(5.0 / np.mean(trend), rel=0.01)


@pytest.mark.slow
def test_heavy_patches_chatter_and_the_run_says_so():
    """0.3 kg patches (the earlier default) under a straight peg sliding at 8.2 mm/s (r/h 4):
    MuJoCo's soft cone pushes them off the peg and the run is invalid, naming the cause."""
    summary = run_scenario(
        load_scenario(STRAIGHT, ["controller.r_over_h=4", "interference.patch_mass_kg=0.3"])
    ).summary.to_json_dict()
    assert any("chattered" in str(r) for r in summary["invalid_reasons"])
    assert summary["fa_n"] < 0.5 * summary["fa_theory_n"]  # what it would have reported


@pytest.fixture(scope="module")
def straight_runs():
    return {
        k: run_scenario(
            load_scenario(
                STRAIGHT,
                ["controller.strategy=linear"] if k == 0 else [f"controller.r_over_h={k}"],
            )
        )
        for k in (0.0, 1.0, 4.0)
    }


# r/h 4 slides at 8.2 mm/s: with 0.3 kg patches they chattered off the peg (f_a 19 % of Eq. 35)
@pytest.mark.xdist_group("straight_runs")  # one worker: the three runs once
@pytest.mark.parametrize("k", [0.0, 1.0, 4.0])
@pytest.mark.parametrize("depth_mm", [6.0, 10.0, 14.0])
def test_straight_peg_follows_eq_35_36(straight_runs, k, depth_mm):
    from screwbench.experiments.interference import theory_wrench

    result = straight_runs[k]
    assert result.status == "inserted"
    fa, mt = measured_at(result.scenario, result.table, depth_mm * 1e-3)
    fa_th, mt_th = theory_wrench(result.scenario, depth_mm * 1e-3)
    assert fa == pytest.approx(fa_th, rel=0.10)
    if k:
        assert mt == pytest.approx(mt_th, rel=0.10)
    else:
        assert mt < 0.02 * fa_th * 0.015  # linear: no friction moment


@pytest.mark.xdist_group("straight_runs")  # one worker: the three runs once
def test_straight_peg_wrench_pitch(straight_runs):
    s = straight_runs[1.0].summary.to_json_dict()
    assert s["h_w_mm"] / s["h_w_theory_mm"] >= 0.95  # Table 4's R_h, paper 82-96 %
    assert s["max_penetration_mm"] < 0.02  # the peg/patch contacts, not the rubber
    for k in (1.0, 4.0):
        tree = straight_runs[k].summary.to_json_dict()
        assert tree["normal_scatter"] < NORMAL_SCATTER_LIMIT
        assert not tree.get("invalid_reasons")


@pytest.mark.slow
@pytest.mark.parametrize("k", TABLE3)
def test_table3_wrench_pitch_straight(k):
    s = run_scenario(load_scenario(STRAIGHT, [f"controller.r_over_h={k}"])).summary.to_json_dict()
    assert s["status"] == "inserted"
    assert s["h_w_mm"] / s["h_w_theory_mm"] >= 0.95
    assert s["fa_n"] == pytest.approx(s["fa_theory_n"], rel=0.10)
    assert s["mt_nm"] == pytest.approx(s["mt_theory_nm"], rel=0.10)


@pytest.mark.slow
def test_table4_taper_trends():
    """f_a falls and M_t rises with r/h (Table 4); the linear f_a is of the paper's order."""
    rows = []
    for k in [0.0, *TABLE3]:
        over = ["controller.strategy=linear"] if k == 0 else [f"controller.r_over_h={k}"]
        s = run_scenario(load_scenario(TAPER, over)).summary.to_json_dict()
        assert s["status"] == "inserted"
        rows.append((s["fa_n"], s["mt_nm"]))
    fa, mt = np.array(rows).T
    assert np.all(np.diff(fa) < 0) and np.all(np.diff(mt) > 0)
    fa_paper = paper.TABLE4[0.0][1]  # the paper's linear f_a
    assert fa_paper / 3 < fa[0] < 3 * fa_paper


@pytest.mark.parametrize("fit", [STRAIGHT, TAPER])
def test_rubber_body_twists_and_stretches_as_a_bar_under_the_bore_load(fit):
    """The rubber body's compliance against closed forms: a straight peg's is
    (D / 3 + L) / (G J) in torsion and (D / 3 + L) / (E A) in tension (the engaged length D
    loaded uniformly, the free length L carrying all of it; engaged J and A of the bore's
    radius); a taper, loaded as its interference rises, is stiffer than the same formula with
    the bore's radius throughout, and softer than its free length alone (the quadrature of
    4001 samples: 1e-4)."""
    from screwbench.experiments.interference import rubber_body_compliance

    L, D, r_h = 0.010, 0.016, 0.015
    scenario = load_scenario(fit, [f"interference.rubber_free_length_mm={L * 1e3:g}"])
    E = theory.shore_a_to_youngs_modulus(65)
    G = E / (2 * (1 + 0.49))
    axial, torsion = rubber_body_compliance(scenario)
    if fit == STRAIGHT:
        r_p = 0.5 * 30.30e-3
        J_in, J_free = math.pi * r_h**4 / 2, math.pi * r_p**4 / 2
        assert torsion == pytest.approx(D / 3 / (G * J_in) + L / (G * J_free), rel=1e-4)
        A_in, A_free = math.pi * r_h**2, math.pi * r_p**2
        assert axial == pytest.approx(D / 3 / (E * A_in) + L / (E * A_free), rel=1e-4)
    else:
        J = math.pi * r_h**4 / 2
        assert L / (G * math.pi * 0.017**4 / 2) < torsion < (D / 3 + L) / (G * J)
    assert rubber_body_compliance(load_scenario(fit)) == (0.0, 0.0)  # null: a rigid body


def test_a_torque_twists_the_held_peg_by_the_chain_and_the_rubber_in_series():
    """MuJoCo's twist of the peg under a torque (free space, arm held) is M times the sensor's,
    the grasp's and the rubber's torsion compliances added (G J from E and nu)."""
    from screwbench.cell.tool import tool_spring
    from screwbench.experiments.interference import rubber_body_compliance

    scenario = load_scenario(STRAIGHT, ["interference.rubber_free_length_mm=10"])
    cfg = scenario.cell_config()
    cell = build_cell(cfg)
    run = RunState(cell)
    data = run.data
    place_tool(run, cell.T_world_tool_at_depth(-0.030))  # above the mouth
    peg = cell.model.body("peg").id
    joint = cell.model.joint("tool_zr")
    torque_nm = 0.4
    for _ in range(4000):
        axis = data.xmat[peg].reshape(3, 3)[:, 2]
        data.xfrc_applied[peg, 3:] = torque_nm * axis
        mujoco.mj_step(cell.model, data)
    twist = abs(float(data.qpos[joint.qposadr[0]]))
    sensor, grip = cfg.tool.sensor_stiffness[5], 3e3  # the scenario's grasp before the rubber
    expected = torque_nm * (1 / sensor + 1 / grip + rubber_body_compliance(scenario)[1])
    assert twist == pytest.approx(expected, rel=0.02)
    assert 1 / tool_spring(cfg)[0][5] == pytest.approx(expected / torque_nm, rel=1e-9)


@pytest.mark.parametrize("k", [0.0, 4.0])
def test_a_rate_dependent_rubber_friction_is_taken_at_the_runs_sliding_speed(k):
    """mu = 0.5 (v / 2 mm/s)^n at v = v_a sqrt(1 + k^2): every peg/patch pair of the compiled
    cell carries it (closed form), and the Winkler theory uses it."""
    from screwbench.experiments.interference import theory_wrench

    n = 0.2
    strategy = "controller.strategy=linear" if k == 0 else f"controller.r_over_h={k:g}"
    over = [strategy, f"interference.friction_speed_exponent={n}"]
    scenario = load_scenario(TAPER, over)
    expected = 0.5 * math.hypot(1.0, k) ** n  # v_a 2 mm/s is the reference speed
    pairs = build_cell(scenario.cell_config()).model.pair_friction[:, 0]
    assert np.allclose(pairs, expected, rtol=1e-12)
    coulomb = load_scenario(TAPER, [strategy])
    fa, mt = theory_wrench(scenario, 0.015)
    fa0, mt0 = theory_wrench(coulomb, 0.015)
    if k:
        assert mt / mt0 == pytest.approx(expected / 0.5, rel=1e-12) and fa > fa0
    else:  # the linear run slides at the reference speed
        assert fa == pytest.approx(fa0, rel=1e-12) and mt == mt0 == 0.0


def test_stroke_ends_keep_complete_strokes_only():
    """Strokes of 4 (cut by the series' start), 10, 10 and 7 samples (cut by its end): the
    last 40 % of the two complete ones are kept, nothing of the cut ones."""
    from screwbench.experiments.interference import _stroke_ends

    dtheta = np.r_[np.full(4, 1.0), np.full(10, -1.0), np.full(10, 1.0), np.full(7, -1.0)]
    expected = np.zeros(len(dtheta), dtype=bool)
    expected[10:14] = expected[20:24] = True
    assert np.array_equal(_stroke_ends(dtheta), expected)


def _reciprocating_table(strokes: int, cut: int) -> np.ndarray:
    """A synthetic run at 2 mm/s: strokes of 50 samples (one 0.9 mm motion step), each a
    reversal's transient (first half: F_z -40 N, |M_z| 0.2 N m) then its steady end (F_z -10 N,
    M_z +-1 N m), and a last stroke cut by the run's end after `cut` samples (all transient)."""
    from screwbench.sim.result import COLUMNS, DEPTH, DTHZ, FZ, MZ

    n = 50 * strokes + cut
    i = np.arange(n)
    sign = np.where((i // 50) % 2 == 0, 1.0, -1.0)
    steady = i % 50 >= 25
    table = np.zeros((n, len(COLUMNS)))
    table[:, DEPTH] = 0.018 * i  # mm: 0.9 mm per stroke
    table[:, DTHZ] = 0.1 * sign
    table[:, FZ] = np.where(steady, -10.0, -40.0)
    table[:, MZ] = sign * np.where(steady, 1.0, 0.2)
    return table


def test_the_steady_reading_leaves_out_a_stroke_cut_by_the_runs_end():
    """The run's last cycle (the window of two motion steps, 13.8-15.6 mm) holds a stroke cut
    by its start, one complete stroke and one stopped by the run's end mid-transient: only the
    complete stroke's steady end is read, f_a 10 N and M_t 1 N m exactly (the old reading took
    the cut stroke's last samples, the transient's 40 N, as its steady end)."""
    from screwbench.experiments.interference import summarize

    table = _reciprocating_table(strokes=17, cut=20)
    scenario = load_scenario(STRAIGHT, ["run.depth_mm=15.6", "run.window_mm=[12,15.6]"])
    fa, mt = measured_at(scenario, table, 14.7e-3)
    assert fa == pytest.approx(10.0, abs=1e-9) and mt == pytest.approx(1.0, abs=1e-9)
    s = summarize(scenario, table)
    assert s["fa_n"] == pytest.approx(10.0, abs=1e-9)
    assert s["h_w_mm"] == pytest.approx(100.0, abs=1e-6)  # 1e3 M_t / f_a


def test_a_window_without_a_complete_stroke_is_not_read():
    """One stroke through the whole window: no steady end to read, and the run says so."""
    from screwbench.experiments.interference import summarize
    from screwbench.sim.result import DTHZ

    table = _reciprocating_table(strokes=17, cut=20)
    table[:, DTHZ] = 0.1  # one stroke throughout: nothing complete inside the window
    scenario = load_scenario(STRAIGHT, ["run.depth_mm=15.6", "run.window_mm=[12,15.6]"])
    with pytest.raises(ValueError, match="no complete stroke"):
        measured_at(scenario, table, 14.7e-3)
    assert summarize(scenario, table)["fa_n"] is None
