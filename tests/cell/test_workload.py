"""What MuJoCo may leave out of a step (`cell.workload`): clearing unmatched collision bits
keeps every geom pair MuJoCo tests; the sleep filter skips the static bodies and freezes no
tree; a switched-off pair joins two static geoms out of each other's reach; the arm/table gap
is a lower bound of `mj_geomDistance` and switches the arm's contacts back on before a link
reaches the table; a period's sensors, computed in its last step only, read as with every step
computing them."""

from __future__ import annotations

import copy

import mujoco
import numpy as np

from conftest import cached_cell
from screwbench import CellConfig
from screwbench.cell import workload
from screwbench.cell.motion import press_against_wall
from screwbench.cell.run_state import RunState
from screwbench.cell.stepping import Stepper
from screwbench.robots.arm_builder import ARM_CONTYPE

_SLEEP = int(mujoco.mjtEnableBit.mjENBL_SLEEP)
_STATE = mujoco.mjtState.mjSTATE_INTEGRATION


def _tested_pairs(contype: np.ndarray, conaffinity: np.ndarray) -> set[tuple[int, int]]:
    """The geom pairs MuJoCo's filter lets through (its rule, written out)."""
    n = len(contype)
    return {
        (i, j)
        for i in range(n)
        for j in range(i + 1, n)
        if (contype[i] & conaffinity[j]) or (contype[j] & conaffinity[i])
    }


def test_clearing_unmatched_bits_keeps_every_tested_pair():
    rng = np.random.default_rng(3)
    xml = "".join(f'<geom size=".1" pos="{i} 0 0"/>' for i in range(12))
    model = mujoco.MjModel.from_xml_string(f"<mujoco><worldbody>{xml}</worldbody></mujoco>")
    for _ in range(50):
        model.geom_contype[:] = rng.integers(0, 16, 12)
        model.geom_conaffinity[:] = rng.integers(0, 16, 12)
        before = _tested_pairs(model.geom_contype.copy(), model.geom_conaffinity.copy())
        workload.clear_unmatched_bits(model)
        assert _tested_pairs(model.geom_contype, model.geom_conaffinity) == before
        # what is left matches something: no geom stays in the broad phase for nothing
        for g in range(12):
            assert (
                not model.geom_contype[g] or (model.geom_contype[g] & model.geom_conaffinity).any()
            )


def test_cell_collision_bits_only_where_they_meet(irb_cell):
    m = irb_cell.model
    # the chamfered peg meets the plate and the floor through pairs: their bit is gone
    plate = [m.geom("floor").id, m.geom("top_0").id]
    assert not m.geom_conaffinity[plate].any()
    assert m.geom_contype[m.geom_contype > 0].tolist() == [ARM_CONTYPE] * 4


def test_sleep_filter_freezes_no_tree_and_changes_nothing():
    """The arm held still for 3 s (MuJoCo's sleep would take a resting tree after ~10 steps
    below `sleep_tolerance`): no tree falls asleep, and the state equals the one stepped with
    the filter off, bit for bit."""
    cell = cached_cell(CellConfig())
    assert cell.model.opt.enableflags & _SLEEP
    assert (cell.model.tree_sleep_policy == int(mujoco.mjtSleepPolicy.mjSLEEP_NEVER)).all()
    states = []
    for filtered in (True, False):
        run = RunState(cell)
        m, d = run.model, run.data
        if not filtered:  # (the run's own model: the cell's keeps its filter)
            m.opt.enableflags &= ~_SLEEP
            mujoco.mj_resetDataKeyframe(m, d, m.key("home").id)
            mujoco.mj_forward(m, d)
        mujoco.mj_step(m, d, 6000)
        if filtered:
            assert (d.tree_asleep < 0).all() and d.ntree_awake == m.ntree
            static = m.body_weldid[m.geom_bodyid] == 0
            assert (
                d.body_awake[m.geom_bodyid[static]] == int(mujoco.mjtSleepState.mjS_STATIC)
            ).all()
        states.append(np.r_[d.qpos, d.qvel, d.qacc, d.sensordata, d.geom_xpos.ravel()])
    assert np.array_equal(states[0], states[1])


def _arm_poses(cell, rng, n):
    """Random joint positions about home (+-60 deg on joints 2 and 3, +-90 on the wrist)."""
    span = np.radians([90, 60, 60, 90, 90, 90])
    return cell.q_home + rng.uniform(-1, 1, (n, 6)) * span


def test_table_gap_is_a_lower_bound_of_the_distance(irb_cell):
    cell, m = irb_cell, irb_cell.model
    reach = workload.TableReach.of(m, ARM_CONTYPE)
    assert reach is not None and len(reach.tables) == 1
    d = mujoco.MjData(m)
    fromto = np.zeros(6)
    equal = 0
    for q in [cell.q_home, *_arm_poses(cell, np.random.default_rng(0), 200)]:
        d.qpos[:6] = q
        mujoco.mj_kinematics(m, d)
        distance = min(
            mujoco.mj_geomDistance(m, d, int(g), int(reach.tables[0]), 10.0, fromto)
            for g in reach.arm_geoms
        )
        gap = reach.gap_m(d)
        assert gap <= distance + 1e-12, (q, gap, distance)
        equal += abs(gap - distance) < 1e-9
        if q is cell.q_home:  # link 5 above the table's face: the vertical gap, 0.139 m
            assert abs(gap - distance) < 1e-9 and 0.1 < gap < 0.2
    # a link over the table's face is as far as the bound says (elsewhere it is farther)
    assert equal > 20


def test_arm_meets_the_table_when_a_link_comes_near(irb_cell):
    """Far: the arm's contype is off; lowered towards the table: on again, before the gap
    closes, and a link driven into the table makes a contact with it."""
    cell, run = irb_cell, RunState(irb_cell)
    m, d = run.model, run.data
    reach = workload.TableReach.of(m, ARM_CONTYPE)
    try:
        reach.update(d, 0.012)
        assert not reach.acting and not m.geom_contype[reach.arm_geoms].any()
        assert reach.gap_m(d) > workload.FLOOR_M
        # bend the shoulder and the elbow down until a link is within the floor of the table
        q = cell.q_home.copy()
        for _ in range(400):
            q[1] += np.radians(0.5)
            q[2] += np.radians(0.5)
            d.qpos[:6] = q
            mujoco.mj_forward(m, d)
            reach._wait = 0
            reach.update(d, 0.012)
            if reach.gap_m(d) < 0:
                break
            assert reach.acting == (reach.gap_m(d) <= workload.FLOOR_M)
        assert reach.gap_m(d) < 0 and reach.acting
        mujoco.mj_forward(m, d)
        table = int(reach.tables[0])
        geoms = {(int(c.geom1), int(c.geom2)) for c in d.contact[: d.ncon]}
        assert any(table in pair for pair in geoms)
    finally:
        reach.update(d, None)
    assert reach.acting and (m.geom_contype[reach.arm_geoms] == ARM_CONTYPE).all()


def test_a_moving_link_waits_less():
    """The recheck comes sooner the faster the arm moves: at 1 m/s a 12 ms period spends 36 mm
    of slack, so a link 0.14 m above the table is checked every period or two."""
    cell = cached_cell(CellConfig())
    run = RunState(cell)
    m, d = run.model, run.data
    reach = workload.TableReach.of(m, ARM_CONTYPE)
    try:
        reach.update(d, 0.012)
        assert reach._wait == workload.RECHECK_PERIODS - 1  # at rest: the longest wait
        d.qvel[:6] = [0, 2.0, 0, 0, 0, 0]  # the shoulder at 2 rad/s: links at ~1 m/s
        mujoco.mj_forward(m, d)
        reach._wait = 0
        reach.update(d, 0.012)
        slack = reach.gap_m(d) - workload.FLOOR_M
        per_period = workload.MOTION_SAFETY * reach.speed_m_s(d) * 0.012
        assert reach.speed_m_s(d) > 0.5
        # the bound against MuJoCo's own velocity of each geom (at its centre, world frame)
        bound = 0.0
        for g in reach.arm_geoms:
            v = np.zeros(6)
            mujoco.mj_objectVelocity(m, d, mujoco.mjtObj.mjOBJ_GEOM, int(g), v, 0)
            bound = max(bound, np.linalg.norm(v[3:]) + np.linalg.norm(v[:3]) * m.geom_rbound[g])
        assert abs(reach.speed_m_s(d) - bound) < 1e-12
        assert reach._wait == max(0, int(slack / per_period) - 1) < 3
    finally:
        reach.update(d, None)


def test_a_period_reads_its_sensors_as_if_every_step_computed_them():
    cell = cached_cell(CellConfig())
    run = RunState(cell)
    m, a = run.model, run.data
    b = copy.copy(a)  # (MuJoCo's mj_copyData)
    stepper = Stepper(run, 0.012)
    q = cell.q_home.copy()
    q[5] += 0.01  # a set-point away from home: the servos accelerate the arm
    a.ctrl[:6] = b.ctrl[:6] = q
    for _ in range(5):
        # b first: the stepper switches the model's pairs for the next period after it steps
        mujoco.mj_step(m, b, stepper.substeps)  # every step with its sensors
        stepper.advance()
        assert np.array_equal(a.sensordata, b.sensordata)
        assert np.array_equal(a.qpos, b.qpos)
    assert not m.opt.disableflags & int(mujoco.mjtDisableBit.mjDSBL_SENSOR)
    assert np.abs(a.sensordata).max() > 0


def test_a_switched_off_pair_joins_two_static_geoms_out_of_reach():
    """A pair switched off points both its geoms at the parking boxes (`cell.stages`): two
    static bodies, which MuJoCo's sleep filter drops before the pair's bounding-sphere test,
    20 m apart, so that without the filter that test still drops the pair: a peg pressed on
    the wall makes the same contacts and the same motion with the filter off as on. With a
    margin that reaches across the 20 m, the parked pairs make contacts only with the filter
    off: the filter is what drops them, before their margin and sphere tests."""
    cell = cached_cell(CellConfig())
    run = RunState(cell)  # (its own model: what the test switches stays out of the cell's)
    m, st, d = run.model, run.stages, run.data
    press_against_wall(run, 20.0, 0.01)
    run.stage_contacts()  # every pair of the side stage
    mujoco.mj_step(m, d, 300)
    run.stage_contacts(0.012)  # only those the peg can reach in a period
    flags = m.opt.enableflags
    on, off = st.acting, ~st.acting
    assert off.sum() > 100 and on.any()
    g1, g2 = m.pair_geom1[st.pair_ids], m.pair_geom2[st.pair_ids]
    assert np.array_equal(g1[on], st.pegs[on]) and np.array_equal(g2[on], st.partners[on])
    assert (m.geom_bodyid[st.pegs] == m.site_bodyid[st.tip_site]).all()  # the peg's geoms
    assert set(zip(g1[off].tolist(), g2[off].tolist(), strict=True)) == {
        (st.peg_parking, st.parking)
    }
    parked = [st.peg_parking, st.parking]
    assert (m.body_weldid[m.geom_bodyid[parked]] == 0).all()  # welded to the world
    assert mujoco.mj_geomDistance(m, d, *parked, 50.0, None) > 19.0
    state = np.empty(mujoco.mj_stateSize(m, _STATE))
    mujoco.mj_getState(m, d, state, _STATE)

    def period(sleep: bool) -> tuple[list[tuple[int, int]], np.ndarray, np.ndarray]:
        m.opt.enableflags = flags if sleep else flags & ~_SLEEP
        e = mujoco.MjData(m)  # (the run's model, its pairs as the selection left them)
        mujoco.mj_setState(m, e, state, _STATE)
        mujoco.mj_step(m, e, 24)  # a control period
        pairs = sorted(zip(e.contact.geom1.tolist(), e.contact.geom2.tolist(), strict=True))
        return pairs, e.qpos.copy(), e.efc_force.copy()

    (pairs_on, q_on, f_on), (pairs_off, q_off, f_off) = period(True), period(False)
    assert pairs_on and pairs_on == pairs_off
    assert np.array_equal(q_on, q_off) and np.array_equal(f_on, f_off)
    m.pair_margin[st.pair_ids[off]] = 100.0  # every parked pair within its margin
    with_filter, without = period(True)[0], period(False)[0]
    assert with_filter == pairs_on
    assert (st.peg_parking, st.parking) in without
