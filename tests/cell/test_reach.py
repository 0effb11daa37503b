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


def _place(cell, data, x, y, depth, tilt_rad, azimuth_rad):
    T = cell.T_world_hole @ _translation(x, y, depth)
    axis = np.array([math.cos(azimuth_rad), math.sin(azimuth_rad), 0.0])
    T[:3, :3] = T[:3, :3] @ rotation(axis, tilt_rad)
    place_tool(cell, data, T)


def _bounds_and_distances(cell, data):
    st, m = cell.stages, cell.model
    tip, axis = data.site_xpos[st.tip_site], data.site_xmat[st.tip_site][2::3]
    gap = st.reach.bound(tip, axis)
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
    data, rng = cell.make_data(), np.random.default_rng(7)
    for _ in range(60):
        x, y = rng.uniform(-0.2e-3, 0.2e-3, 2)
        _place(
            cell, data, x, y, rng.uniform(-1.5e-3, 15e-3), math.radians(rng.uniform(0, 1.5)),
            rng.uniform(0, 2 * math.pi),
        )  # fmt: skip
        gap, dist = _bounds_and_distances(cell, data)
        near = dist < 3e-3  # mj_geomDistance stops at distmax
        assert np.all(gap[near] <= dist[near] + 1e-9)


def test_the_bound_is_the_distance_to_the_facet_the_peg_faces(irb_cell):
    # Square in the bore, s off the axis towards facet 0: the wall's plane is c - s away.
    data = irb_cell.make_data()
    _place(irb_cell, data, 8e-6, 0.0, 5e-3, 0.0, 0.0)
    gap, dist = _bounds_and_distances(irb_cell, data)
    m, st = irb_cell.model, irb_cell.stages
    tip = irb_cell.T_world_hole[:3, :3].T @ (data.site_xpos[st.tip_site] - st.hole_origin)
    j = next(j for j, p in enumerate(st.pair_ids) if m.pair(p).name == "peg-wall_0")
    assert 5e-6 < tip[0] < 11e-6 and abs(tip[1]) < 1e-6  # where the arm put it
    assert gap[j] == pytest.approx(irb_cell.radial_clearance_m - tip[0], abs=1e-9)
    assert gap[j] == pytest.approx(dist[j], abs=1e-9)


def _both(overrides):
    runs = {
        prune: run_scenario(
            load_scenario(TABLE5, [*SHORT, *overrides, f"run.prune_pairs={str(prune).lower()}"])
        )
        for prune in (True, False)
    }
    return runs[True], runs[False]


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
def test_pruned_runs_are_bit_identical_to_full_ones(overrides):
    pruned, full = _both(overrides)
    assert pruned.status == full.status
    assert np.array_equal(pruned.table, full.table)
    stages = pruned.cell.stages
    assert stages.pruned and stages.acting.sum() < 0.5 * stages._groups(stages.active).sum()


def test_a_peg_that_outruns_its_selection_steps_the_period_again(monkeypatch):
    # No floor and no speed margin: the selection holds only the pairs touching now, so the
    # peg's next move along the wall leaves it and the period is stepped again.
    monkeypatch.setattr(reach, "TAU_FLOOR_M", 0.0)
    monkeypatch.setattr(reach, "MOTION_SAFETY", 0.0)
    pruned, full = _both(["run.seed=1", "controller.strategy=screw", "controller.r_over_h=2"])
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
