"""Only the pairs the peg can reach (`cell.reach`): the distance bound is a lower bound of
`mj_geomDistance` on every staged pair at random poses and equals it on the facet the peg faces;
runs with the pruning are bit-identical to runs with every staged pair evaluated, also when the
peg is made to outrun the selection (the period stepped again); a geom's support along a
direction is its farthest surface point."""

from __future__ import annotations

import math

import mujoco
import numpy as np
import pytest

from conftest import SCENARIOS, cached_cell
from screwbench import load_scenario, run_scenario
from screwbench.cell import reach
from screwbench.cell.frames import rotation
from screwbench.cell.probe import _translation, place_tool
from screwbench.cell.run_state import RunState
from screwbench.sim import insertion

TABLE5 = SCENARIOS / "table5.yaml"
SHORT = ["run.depth_mm=4", "run.window_mm=[1,4]"]


def _tilted_cell():
    """The Table 5 cell with a hole tilted 0.3 deg and offset 0.1 mm (bounds in a tilted frame)."""
    sc = load_scenario(
        TABLE5,
        [
            "misalignment.draw_tilt_deg=null",
            "misalignment.draw_offset_mm=null",
            "misalignment.hole_tilt_deg=0.3",
            "misalignment.hole_tilt_azimuth_deg=40",
            "misalignment.hole_offset_mm=[0.1,0]",
        ],
    )
    return cached_cell(sc.cell_config())


def _place(run, x, y, depth, tilt_rad, azimuth_rad):
    T = run.cell.T_world_hole @ _translation(x, y, depth)
    axis = np.array([math.cos(azimuth_rad), math.sin(azimuth_rad), 0.0])
    T[:3, :3] = T[:3, :3] @ rotation(axis, tilt_rad)
    place_tool(run, T)


def _bounds_and_distances(run):
    st, m, data = run.stages, run.model, run.data
    tip, axis = data.site_xpos[st.tip_site], data.site_xmat[st.tip_site][2::3]
    gap = st.reach.geometry.bound(tip, axis)
    dist = np.array(
        [
            mujoco.mj_geomDistance(m, data, st.pegs[j], st.partners[j], 3e-3, None)
            for j in range(len(st.pair_ids))
        ]
    )
    return gap, dist


@pytest.mark.parametrize("which", ["square", "tilted"])
def test_the_bound_never_exceeds_the_distance(irb_cell, which):
    cell = irb_cell if which == "square" else _tilted_cell()
    run, rng = RunState(cell), np.random.default_rng(7)
    for _ in range(60):
        x, y = rng.uniform(-0.2e-3, 0.2e-3, 2)
        _place(
            run, x, y, rng.uniform(-1.5e-3, 15e-3), math.radians(rng.uniform(0, 1.5)),
            rng.uniform(0, 2 * math.pi),
        )  # fmt: skip
        gap, dist = _bounds_and_distances(run)
        near = dist < 3e-3  # mj_geomDistance stops at distmax
        assert np.all(gap[near] <= dist[near] + 1e-9)


def test_the_bound_is_the_distance_to_the_facet_the_peg_faces(irb_cell):
    # Square in the bore, s off the axis towards facet 0: the wall's plane is c - s away.
    run = RunState(irb_cell)
    data = run.data
    _place(run, 8e-6, 0.0, 5e-3, 0.0, 0.0)
    gap, dist = _bounds_and_distances(run)
    m, st = run.model, run.stages
    tip = irb_cell.T_world_hole[:3, :3].T @ (data.site_xpos[st.tip_site] - st.hole_origin)
    j = next(j for j, p in enumerate(st.pair_ids) if m.pair(p).name == "peg-wall_0")
    assert 5e-6 < tip[0] < 11e-6 and abs(tip[1]) < 1e-6  # where the arm put it
    assert gap[j] == pytest.approx(irb_cell.radial_clearance_m - tip[0], abs=1e-9)
    assert gap[j] == pytest.approx(dist[j], abs=1e-9)


def _both(overrides, monkeypatch=None):
    """The run with its pairs pruned and the run with every staged pair, and (with
    `monkeypatch`) the pruned run's state at its end."""
    states = []
    if monkeypatch is not None:

        class Kept(RunState):
            def __init__(self, cell):
                super().__init__(cell)
                states.append(self)

        monkeypatch.setattr(insertion, "RunState", Kept)
    runs = {
        prune: run_scenario(
            load_scenario(TABLE5, [*SHORT, *overrides, f"run.prune_pairs={str(prune).lower()}"])
        )
        for prune in (True, False)
    }
    return runs[True], runs[False], states[0] if states else None


@pytest.mark.parametrize(
    "overrides",
    [
        ["run.seed=3"],  # linear, the drawn tilt: side contact
        ["run.seed=1", "controller.strategy=screw", "controller.r_over_h=2"],
        # crossing the chamfers (the mouth's pairs): a 0.5 mm offset, square
        [
            "misalignment.hole_offset_mm=[0.5,0]",
            "misalignment.draw_tilt_deg=null",
            "misalignment.draw_peg_offset_mm=null",
        ],
        # landing on the top plate beside the mouth: the pairs' axial separation closes
        [
            "misalignment.hole_offset_mm=[3,0]",
            "misalignment.draw_tilt_deg=null",
            "misalignment.draw_peg_offset_mm=null",
        ],
        # a contact margin: pairs make contacts 10 um before they touch
        ["run.seed=1", "cell.contact.margin_mm=0.01"],
    ],
    ids=["linear", "screw", "chamfer", "top_face", "margin"],
)
def test_pruned_runs_are_bit_identical_to_full_ones(overrides, monkeypatch):
    pruned, full, state = _both(overrides, monkeypatch)
    assert pruned.status == full.status
    assert np.array_equal(pruned.table, full.table)
    stages = state.stages
    assert stages.pruned and stages.acting.sum() < 0.5 * stages._groups(stages.active).sum()


def test_a_peg_that_outruns_its_selection_steps_the_period_again(monkeypatch):
    # No floor and no speed margin: the selection holds only the pairs touching now, so the
    # peg's next move along the wall leaves it and the period is stepped again.
    monkeypatch.setattr(reach, "TAU_FLOOR_M", 0.0)
    monkeypatch.setattr(reach, "MOTION_SAFETY", 0.0)
    pruned, full, _ = _both(["run.seed=1", "controller.strategy=screw", "controller.r_over_h=2"])
    assert pruned.summary.periods_repeated > 0
    assert full.summary.periods_repeated == 0
    assert np.array_equal(pruned.table, full.table)


def test_geom_support_is_the_farthest_surface_point_along_a_direction():
    """`geom_support_m` against the shape's own points: a box's corners, a capsule's end balls,
    a cylinder's rim circles (sampled: the support lies between the farthest sample and it plus
    the sampling's chord sag), a sphere's radius; None for a mesh."""
    rng = np.random.default_rng(7)
    size = np.array([0.03, 0.02, 0.05])
    phi = np.linspace(0.0, 2.0 * math.pi, 3600, endpoint=False)
    for _ in range(50):
        q = rng.normal(size=4)
        R = np.empty(9)
        mujoco.mju_quat2Mat(R, q / np.linalg.norm(q))
        R3 = R.reshape(3, 3)
        d = rng.normal(size=3)
        d /= np.linalg.norm(d)
        corners = np.array([[sx, sy, sz] for sx in (-1, 1) for sy in (-1, 1) for sz in (-1, 1)])
        box = reach.geom_support_m(int(mujoco.mjtGeom.mjGEOM_BOX), size, R, d)
        assert box == pytest.approx(((corners * size) @ R3.T @ d).max(), abs=1e-15)
        ends = np.outer([-size[1], size[1]], R3[:, 2])
        capsule = reach.geom_support_m(int(mujoco.mjtGeom.mjGEOM_CAPSULE), size, R, d)
        assert capsule == pytest.approx((ends @ d).max() + size[0], abs=1e-15)
        rim = size[0] * (np.outer(np.cos(phi), R3[:, 0]) + np.outer(np.sin(phi), R3[:, 1]))
        farthest = max(((rim + e) @ d).max() for e in ends)
        cylinder = reach.geom_support_m(int(mujoco.mjtGeom.mjGEOM_CYLINDER), size, R, d)
        assert farthest - 1e-15 <= cylinder <= farthest + size[0] * (1 - math.cos(math.pi / 3600))
        assert reach.geom_support_m(int(mujoco.mjtGeom.mjGEOM_SPHERE), size, R, d) == size[0]
        assert reach.geom_support_m(int(mujoco.mjtGeom.mjGEOM_MESH), size, R, d) is None


def test_the_closing_speeds_are_numpys_projections():
    """`closing_speeds_m_s` (plain floats) against numpy's vector products: the speed across
    the hole axis, the signed speed along it, and the angular velocity less its spin about the
    peg's own axis."""
    rng = np.random.default_rng(11)
    for _ in range(200):
        twist = rng.normal(size=6) * rng.choice([1e-6, 1e-3, 1.0])
        a, u = (v / np.linalg.norm(v) for v in rng.normal(size=(2, 3)))
        w, v = twist[:3], twist[3:]
        along = v @ a
        expected = (np.linalg.norm(v - along * a), along, np.linalg.norm(w - (w @ u) * u))
        got = reach.closing_speeds_m_s(twist.tolist(), a.tolist(), u.tolist())
        scale = np.linalg.norm(twist)
        assert got == pytest.approx(expected, rel=1e-9, abs=1e-12 * scale)


def test_the_motion_bound_is_numpys_displacement_and_tilt(irb_cell):
    """`PairReach.closed_m` (plain floats on the run's views) against numpy: the tip's
    displacement across and along the hole axis since the last selection, and the change of
    the peg's axis times the core's levers."""
    run, rng = RunState(irb_cell), np.random.default_rng(5)
    st = run.stages
    tip, axis = run.data.site_xpos[st.tip_site], run.data.site_xmat[st.tip_site][2::3]
    hole_axis = irb_cell.T_world_hole[:3, 2]
    for _ in range(20):
        _place(run, *rng.uniform(-0.1e-3, 0.1e-3, 2), 5e-3, math.radians(rng.uniform(0, 1)), 0.0)
        st.reach.select(0.012, np.ones(len(st.pair_ids), dtype=bool))
        tip0, axis0 = tip.copy(), axis.copy()
        _place(
            run, *rng.uniform(-0.1e-3, 0.1e-3, 2), rng.uniform(4e-3, 6e-3),
            math.radians(rng.uniform(0, 1)), rng.uniform(0, 2 * math.pi),
        )  # fmt: skip
        d = tip - tip0
        along = abs(d @ hole_axis)
        tilt = np.linalg.norm(axis - axis0)
        sin_tilt = np.linalg.norm(np.cross(axis0, hole_axis))
        across = np.linalg.norm(d - (d @ hole_axis) * hole_axis)
        expected = (
            across + st.reach.lever_across_m * tilt + along * sin_tilt,
            along + st.reach.geometry.axial_lever_m * tilt,
        )
        assert tilt > 0 and along > 0
        assert st.reach.closed_m() == pytest.approx(expected, rel=1e-9, abs=1e-15)
        budget = st.reach.closed_m()[1]  # at a budget of exactly that: outran, not below it
        st.reach.budget_across_m, st.reach.budget_along_m = math.inf, budget
        assert st.reach.outran() and not st.reach.outran(1.0 + 1e-9)
