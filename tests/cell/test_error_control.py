"""The step's error control on the contact (`cell.error_control`): a period that leaves a
contact deeper than the converged contact allows is stepped again at a finer step; where
nothing trips the run is the run without it, bit for bit; the decisions are deterministic."""

from __future__ import annotations

from types import SimpleNamespace

import numpy as np
import pytest

from conftest import SCENARIOS
from screwbench import build_cell, load_scenario, run_scenario
from screwbench.cell.error_control import TRIP_M, ErrorControl, ErrorControlConfig, settled
from screwbench.cell.frames import pose
from screwbench.cell.pairs import contact_radii_m
from screwbench.cell.probe import peg_wall_distance, place_tool
from screwbench.cell.run_state import RunState
from screwbench.cell.stepping import Stepper
from screwbench.sim.validity import PENETRATION_LIMIT_M

TABLE5 = SCENARIOS / "table5.yaml"
# A user's tighter fit (issue 36): 10 um radial clearance, mu 0.25, 1.5 mm/s. Seed 44 stalls at
# 7.1 mm with 7.6 um of penetration at the coarse step; a uniform 0.25 or 0.125 ms step
# inserts it with 0.8-0.9 um.
TIGHT = [
    "cell.peg_diameter_mm=29.98",
    "cell.friction=0.25",
    "controller.insertion_speed_mm_s=1.5",
    "run.seed=44",
    "run.depth_mm=10",
    "run.window_mm=[8,10]",
]
OFF = "run.error_control=false"


def _run(overrides: list[str]):
    return run_scenario(load_scenario(TABLE5, overrides))


def test_a_tight_fit_is_valid_under_error_control_and_its_decisions_are_deterministic():
    # (about 6 s) Seed 44 of the tight fit (10 um radial, mu 0.25): valid and inserted, its
    # contact within the limit; the same inputs give the same decisions, bit for bit. (It
    # passed 7.6 um into a wall at the coarse step while the contact there was 4.6 times
    # Hertz's; with the stiffness solved for the integrator's row factor nothing of it trips:
    # the landings the trip catches are the constructed events below.)
    a, b = _run(TIGHT), _run(TIGHT)
    s, refined = a.summary, a.summary.refinement
    assert s.is_valid and s.status == "inserted"
    assert s.max_penetration_mm * 1e-3 <= PENETRATION_LIMIT_M
    assert refined.unresolved_periods == 0
    # every control period is counted once, at the step it was kept at: one row each
    assert sum(refined.periods_by_halvings) == len(a.table)
    np.testing.assert_array_equal(a.table, b.table)  # the same inputs, the same decisions


def test_where_nothing_trips_nor_stalls_the_run_is_the_run_without_error_control_bit_for_bit():
    # (about 3 s) A Table 5 draw: its contacts stay at 0.7 um, under the 2 um trip.
    short = ["run.depth_mm=6", "run.window_mm=[4,6]"]
    on, off = _run(short), _run([*short, OFF])
    assert on.summary.refinement.refined_periods == 0
    np.testing.assert_array_equal(on.table, off.table)


def _calm_data():
    return SimpleNamespace(ncon=0)


def test_the_level_a_period_needed_is_kept_and_relaxed_after_calm_periods():
    control = ErrorControl(config=ErrorControlConfig(max_halvings=3, relax_periods=2))
    control.after_period(2, 0.005, _calm_data(), tripped=True)  # a period needed two halvings
    assert control.level == 2 and control.periods_at == [0, 0, 1, 0]
    control.after_period(2, 0.005, _calm_data(), tripped=False)
    assert control.level == 2  # one calm period: kept
    control.after_period(2, 0.005, _calm_data(), tripped=False)
    assert control.level == 1  # two in a row: one halving fewer
    for _ in range(2):
        control.after_period(1, 0.005, _calm_data(), tripped=False)
    assert control.level == 0
    summary = control.summary()
    assert summary["refined_periods"] == 5 and summary["tripped_periods"] == 1
    assert summary["refined_depth_range_mm"] == [5.0, 5.0]
    assert control.unresolved == 0


def test_a_stall_holds_the_level_at_the_stall_step_until_it_ends():
    control = ErrorControl(
        config=ErrorControlConfig(max_halvings=5, relax_periods=2, stall_halvings=3)
    )
    control.hold(True)  # the loop saw a stall: the next period starts at 3 halvings
    assert control.level == 3
    for _ in range(5):  # calm periods do not relax it while the stall lasts
        control.after_period(control.level, 0.0, _calm_data(), tripped=False)
        control.hold(True)
    assert control.level == 3 and control.stalled == 6
    control.after_period(4, 0.004, _calm_data(), tripped=True)  # a trip still goes finer
    assert control.level == 4
    control.hold(False)  # the stall ended: relaxed as after any refinement
    levels = []
    for _ in range(8):
        control.after_period(control.level, 0.0, _calm_data(), tripped=False)
        control.hold(False)
        levels.append(control.level)
    assert levels == [4, 3, 3, 2, 2, 1, 1, 0]
    assert control.summary()["stalled_periods"] == 6
    off = ErrorControl(config=ErrorControlConfig(stall_halvings=0))
    off.hold(True)
    assert off.level == 0  # (0: a stall is stepped as any other period)
    clamped = ErrorControl(config=ErrorControlConfig(max_halvings=2, stall_halvings=3))
    clamped.hold(True)
    assert clamped.level == 2  # (never finer than the finest step)


def _contact_data(depth_m: float):
    """One contact `depth_m` deep, not at rest: its spring pushes (a_ref 100 m/s^2), it carries
    no force (a landing's, `cell.error_control.settled`)."""
    return SimpleNamespace(
        ncon=1,
        contact=SimpleNamespace(
            includemargin=np.zeros(1), dist=np.array([-depth_m]), efc_address=np.array([0])
        ),
        efc_aref=np.array([100.0]),
        efc_R=np.ones(1),
        efc_force=np.zeros(1),
        efc_KBIP=np.zeros((1, 4)),
        efc_vel=np.zeros(1),
    )


def test_a_finest_period_between_the_trip_and_the_limit_is_the_converged_contact():
    # A wedge's contact at 110 N sits 2.0 um deep at every step (its F / k_n): at the finest
    # step a period within the limit is calm (no step resolves it further) and not
    # unresolved; beyond the limit it is unresolved and holds the finest step.
    control = ErrorControl(config=ErrorControlConfig(max_halvings=3, relax_periods=2))
    control.after_period(3, 0.005, _contact_data(2.5e-6), tripped=True)
    control.after_period(3, 0.005, _contact_data(2.5e-6), tripped=False)
    assert control.level == 3
    control.after_period(3, 0.005, _contact_data(2.5e-6), tripped=False)
    assert control.level == 2 and control.unresolved == 0  # two calm periods: relaxed
    control.after_period(3, 0.005, _contact_data(4e-6), tripped=True)
    assert control.unresolved == 1 and control.level == 3  # beyond the limit
    control.after_period(3, 0.005, _contact_data(4e-6), tripped=False)
    control.after_period(3, 0.005, _contact_data(4e-6), tripped=False)
    assert control.level == 3 and control.unresolved == 3  # never calm
    # The same depth at rest under its load (R f = a_ref: no acceleration, no damping) is a
    # wedge's converged contact: loaded, not unresolved.
    at_rest = _contact_data(4e-6)
    at_rest.efc_force = np.array([100.0])
    control.after_period(3, 0.005, at_rest, tripped=False)
    assert control.unresolved == 3 and control.loaded == 1


def test_a_contact_is_settled_only_at_rest_under_the_force_its_spring_gives():
    # MuJoCo's force relation R f = a_ref - a: at rest (v = 0, a = 0) R f is the spring's part
    # of a_ref. Four contacts 4 um deep, their springs' part 100 m/s^2 (R = 1): at rest; moving
    # into the wall at the rest's force (B v = -50); carrying no force (a landing); outside the
    # solver (row -1).
    rows = np.array([0, 1, 2, -1])
    data = SimpleNamespace(
        efc_aref=np.array([100.0, 150.0, 100.0]),
        efc_R=np.ones(3),
        efc_force=np.array([100.0, 100.0, 0.0]),
        efc_KBIP=np.array([[0.0, 1e3, 0.5, 0.0], [0.0, 1e3, 0.5, 0.0], [0.0, 1e3, 0.5, 0.0]]),
        efc_vel=np.array([0.0, -0.05, 0.0]),
    )
    np.testing.assert_array_equal(settled(data, rows), [True, False, False, False])
    nothing = SimpleNamespace(efc_aref=np.zeros(0))
    assert not settled(nothing, np.array([-1, -1])).any()  # (no row in the solver at all)


def test_a_stall_is_the_jams_condition_over_a_shorter_time():
    from screwbench.sim.guards import STALL_TIME_S, JamWatch

    period, speed = 0.012, 1e-3
    watch = JamWatch(
        jam_time_s=2.0, jam_speed_fraction=0.1, speed_m_s=speed, period_s=period, fz_ref_n=-100
    )
    rows = round(STALL_TIME_S / period)
    held = np.full(400, 5.0)  # mm: the peg does not move
    moving = 5.0 + 1e3 * speed * period * np.arange(400)  # at v_a
    creeping = 5.0 + 0.05 * 1e3 * speed * period * np.arange(400)  # at 5 % of v_a
    assert not watch.stalling(rows - 1, held, -101.0)  # not yet a stall's time
    assert watch.stalling(rows, held, -101.0) and watch.stalling(rows, creeping, -101.0)
    assert not watch.stalling(rows, moving, -101.0)
    assert not watch.stalling(rows, held, -80.0)  # the push not at its reference
    # a stall first, a jam only after the jam's time
    assert watch.reason(rows, held, -101.0) == ""
    assert watch.reason(round(2.0 / period), held, -101.0)


CENTRED = [
    "misalignment.draw_tilt_deg=null",
    "misalignment.draw_offset_mm=null",
    "misalignment.draw_peg_offset_mm=null",
]


def _pressed_peg(
    overrides: list[str],
    control: ErrorControl | None,
    gap_m: float = 0.3e-6,
    push_n: float = 5.0,
    periods: int = 1,
):
    """The peg 10 mm into the bore, placed `gap_m` off a wall (bisection on its offset, the gap
    measured by `mj_geomDistance`), pushed at the wall with `push_n` from rest, stepped
    `periods` periods of 1 ms."""
    cell = build_cell(load_scenario(TABLE5, [*CENTRED, *overrides]).cell_config())
    run = RunState(cell)
    data = run.data

    def gap_at(offset_m: float) -> float:
        place_tool(run, cell.T_world_hole @ pose(np.eye(3), np.r_[offset_m, 0, 10e-3]))
        return peg_wall_distance(cell, data)

    lo, hi = 0.0, 40e-6
    for _ in range(50):
        lo, hi = ((lo + hi) / 2, hi) if gap_at((lo + hi) / 2) > gap_m else (lo, (lo + hi) / 2)
    assert abs(gap_at(lo) - gap_m) < 1e-9
    data.xfrc_applied[cell.peg_body, :3] = push_n * cell.T_world_hole[:3, 0]
    stepper = Stepper(run, 1e-3, error_control=control)
    for _ in range(periods):
        stepper.advance()
    depth = float((data.contact.includemargin - data.contact.dist).max()) if data.ncon else 0.0
    return depth, data


@pytest.mark.parametrize("push_n", [5.0, 10.0])
def test_a_pressed_peg_off_a_wall_lands_deep_and_is_stepped_as_the_finer_step_would(push_n):
    # (about 1 s each) A constructed event, not a chaotic draw: free for its first 0.5 ms step,
    # the pushed peg crosses the 0.3 um gap and lands deeper than the trip; the error control
    # steps the period again from its start, halving the step until it lands within the trip.
    coarse, landed = _pressed_peg([], None, push_n=push_n)
    assert coarse > TRIP_M
    deep = landed.contact.includemargin - landed.contact.dist > TRIP_M
    assert not settled(landed, landed.contact.efc_address[deep]).any()  # a landing, not a load
    control = ErrorControl()
    controlled, data = _pressed_peg([], control, push_n=push_n)
    assert controlled <= TRIP_M and control.periods_at[0] == 0 and control.unresolved == 0
    halvings = control.periods_at.index(1)
    # An independent computation: the period a uniformly finer run takes from the same state,
    # its contact answering in 2 of its steps as the refined period's does, bit for bit.
    fine, reference = _pressed_peg([f"run.timestep_ms={0.5 / 2**halvings}"], None, push_n=push_n)
    assert fine == controlled
    np.testing.assert_array_equal(data.qpos, reference.qpos)
    np.testing.assert_array_equal(data.qvel, reference.qvel)


def _pressed_1200_n(control: ErrorControl):
    """The peg pressed on the wall with 1,200 N, as a wedge loads its points, for 30 periods;
    (its deepest contact's depth, the state, the contacts' rows deeper than the trip)."""
    depth, data = _pressed_peg([], control, push_n=1200.0, periods=30)
    contact = data.contact
    depths = contact.includemargin - contact.dist
    assert depth > PENETRATION_LIMIT_M
    rows = contact.efc_address[depths > TRIP_M]
    assert np.abs(data.efc_vel[rows]).max() < 1e-5  # at rest: < 10 nm per 1 ms period
    assert data.efc_force[contact.efc_address[depths > 0]].sum() > 1200.0  # the wall holds it
    assert settled(data, rows).all()
    return depth, data


def test_a_contact_at_rest_under_its_load_beyond_the_limit_is_the_converged_contact():
    # (about 3 s) The landing trips (it is not settled); the contacts come to rest beyond the
    # 3.5 um limit, where their springs hold their loads: the converged contact at its load,
    # not an unresolved one, and no reason to keep a finer step: the level relaxes. The rest's
    # depth is the one a uniform run at the finest step reaches (the contact's stiffness is
    # the same at every step, `cell.row_factor`).
    control = ErrorControl()
    depth, _ = _pressed_1200_n(control)
    assert control.tripped >= 1 and control.unresolved == 0 and control.loaded > 0
    assert control.level < control.max_halvings
    uniform, _ = _pressed_peg(["run.timestep_ms=0.015625"], None, push_n=1200.0, periods=30)
    assert depth == pytest.approx(uniform, rel=0.01)


def test_with_trip_settled_a_load_at_rest_keeps_the_finest_step_bit_for_bit():
    # (about 3 s) The rule before issue 36's fifth session (`trip_settled`): a contact deeper
    # than the trip refines its period even at rest, so the loaded wedge stays at the finest
    # step, and the run is the uniform finest-step run bit for bit.
    control = ErrorControl(config=ErrorControlConfig(trip_settled=True))
    depth, data = _pressed_1200_n(control)
    assert control.level == control.max_halvings and control.unresolved == 0
    assert control.loaded > 0
    uniform, reference = _pressed_peg(["run.timestep_ms=0.015625"], None, push_n=1200.0, periods=30)
    assert depth == uniform
    np.testing.assert_array_equal(data.qpos, reference.qpos)


# At 0.5 ms a 600 N push from 0.3 um off the wall lands deep (the error control's case, above);
# 100 N lands within the trip and comes to rest 1 um deep, beyond the soft start's ramp.
@pytest.mark.parametrize(("step_ms", "push_n"), [(0.5, 100.0), (0.125, 600.0), (0.03125, 600.0)])
def test_a_contact_at_rest_carries_its_load_at_the_hertz_stiffness(step_ms, push_n):
    # (under 1 s) An independent computation: Hertz's stiffness at the reference load
    # (`cell.hertz`), against each contact's depth and normal force at rest. Without the
    # discrete integrator's row factor (`cell.row_factor`) the contact carries 1.27 k_n at
    # 0.125 ms and 4.6 k_n at 0.5 ms.
    depth, data = _pressed_peg([f"run.timestep_ms={step_ms}"], None, push_n=push_n, periods=60)
    contact = data.contact
    depths = contact.includemargin - contact.dist
    loaded = depths > 1e-6  # (beyond the soft start's ramp, 0.78 um)
    cfg = load_scenario(TABLE5, CENTRED).cell_config()
    k_n = cfg.contact.normal_stiffness_n_m(*contact_radii_m(cfg))
    normal_n = data.efc_force[contact.efc_address[loaded]]  # (an elliptic cone's normal row)
    assert np.abs(data.efc_vel[contact.efc_address]).max() < 1e-6  # at rest
    assert loaded.any() and normal_n.sum() > 0.5 * push_n  # the wall carries the push
    np.testing.assert_allclose(normal_n / (k_n * depths[loaded]), 1.0, rtol=0.05)
