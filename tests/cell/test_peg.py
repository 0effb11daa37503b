"""The chamfered peg's collision geoms, proven against closed forms with mj_geomDistance at
known offsets, and the friction reallocation through the cylinder side (docs/contact_model.md:
any new peg geometry is proven both ways before the cell relies on it)."""

from __future__ import annotations

import dataclasses
import math

import mujoco
import numpy as np
import pytest

from conftest import cached_cell
from screwbench.cell.check import ideal_config
from screwbench.cell.friction_probe import screw_slide
from screwbench.cell.probe import _translation, place_tool
from screwbench.cell.run_state import RunState
from screwbench.cell.stages import ContactStages

MU = 0.15


def _distance(cell, data, peg_geom: str, partner: str, distmax: float = 2e-3) -> float:
    m = cell.model
    return mujoco.mj_geomDistance(m, data, m.geom(peg_geom).id, m.geom(partner).id, distmax, None)


def _place(run, x=0.0, y=0.0, depth=0.01, tilt_y=0.0):
    """The nominal tool frame (the tip) at (x, y, depth) in the hole frame, tilted about y."""
    T = run.cell.T_world_hole @ _translation(x, y, depth)
    c, s = math.cos(tilt_y), math.sin(tilt_y)
    R = np.array([[c, 0.0, s], [0.0, 1.0, 0.0], [-s, 0.0, c]])
    T[:3, :3] = T[:3, :3] @ R
    place_tool(run, T)


@pytest.mark.parametrize("k", range(8))
def test_the_cylinder_side_has_the_capsules_clearance(irb_cell, k):
    # A round peg s off the axis in a regular N-gon tangent to the bore (as for the capsule).
    run = RunState(irb_cell)
    data = run.data
    n, s, c = irb_cell.config.hole_facets, 15e-6, irb_cell.config.radial_clearance_m
    azimuth = k * math.pi / 4 + (math.pi / 16 if k % 2 else 0.0)
    _place(run, s * math.cos(azimuth), s * math.sin(azimuth), depth=0.02)
    nearest = min(_distance(irb_cell, data, "peg_side", f"wall_{i}") for i in range(n))
    phi = abs((azimuth + math.pi / n) % (2 * math.pi / n) - math.pi / n)
    assert nearest == pytest.approx(c - s * math.cos(phi), abs=2e-9)


@pytest.mark.parametrize("height_m", [1e-4, 1e-3])
def test_the_tip_lands_flat_on_the_top_face(irb_cell, height_m):
    # 3 mm beside the mouth, the end face `height_m` above the top plate (hole frame z = -1 mm).
    run = RunState(irb_cell)
    data = run.data
    top = -irb_cell.config.chamfer_depth_m
    _place(run, x=0.5 * irb_cell.config.hole_diameter_m + 4e-3, depth=top - height_m)
    m = irb_cell.model
    plates = [m.geom(i).name for i in range(m.ngeom) if m.geom(i).name.startswith("top_")]
    nearest = min(_distance(irb_cell, data, "peg_tip", p) for p in plates)
    assert nearest == pytest.approx(height_m, abs=5e-9)  # (the IK places the tool to nm)


def test_the_tip_chamfer_is_parallel_to_the_hole_chamfer(irb_cell):
    # Coaxial, the end face 0.2 mm above the chamfer bottom: both 45 deg cones, so the gap is
    # the same at every height, (R - r + ledge + c_peg - z_tip) cos 45 deg (closed form).
    run = RunState(irb_cell)
    cfg, data = irb_cell.config, run.data
    z_tip, ledge = -0.2e-3, 50e-6
    _place(run, depth=z_tip)
    gap = cfg.radial_clearance_m + ledge + cfg.peg_chamfer_m - z_tip
    n = cfg.hole_facets
    nearest = min(_distance(irb_cell, data, "peg_tip", f"chamfer_{i}") for i in range(n))
    assert nearest == pytest.approx(gap * math.cos(cfg.hole_chamfer_angle_rad), abs=1e-8)


@pytest.mark.parametrize("facets", [64, 256, 1024])
def test_the_tip_mesh_facets_set_its_resolution(facets):
    # `cell.peg_tip_facets` (a numerical device): rings of that many vertices, circumscribed,
    # so the chamfer's gap of the test above is met to within r (sec(pi / n) - 1) cos 45 deg.
    cfg = dataclasses.replace(ideal_config("irb1200_5_09"), peg_tip_facets=facets)
    cell = cached_cell(cfg)
    run = RunState(cell)
    m, data = cell.model, run.data
    mesh = m.geom_dataid[m.geom("peg_tip").id]
    assert m.mesh_vertnum[mesh] % facets == 0 and m.mesh_vertnum[mesh] // facets >= 3
    z_tip, ledge = -0.2e-3, 50e-6
    _place(run, depth=z_tip)
    gap = (cfg.radial_clearance_m + ledge + cfg.peg_chamfer_m - z_tip) * math.cos(
        cfg.hole_chamfer_angle_rad
    )
    nearest = min(_distance(cell, data, "peg_tip", f"chamfer_{i}") for i in range(cfg.hole_facets))
    bulge = 0.5 * cfg.peg_diameter_m * (1 / math.cos(math.pi / facets) - 1)
    assert gap - bulge - 1e-8 <= nearest <= gap + 1e-8


@pytest.mark.parametrize("tilt_deg", [0.3, 0.5, 1.0])
def test_the_capsules_hemisphere_reaches_r_1_minus_cos_beyond_the_rim(irb_cell, tilt_deg):
    # Tilted towards +x (the bottom moves to +x), rim inside the bore: the capsule's nearest
    # point to the +x wall is its hemisphere's, r (1 - cos theta) beyond the cylinder's rim.
    run = RunState(irb_cell)
    data, theta = run.data, math.radians(tilt_deg)
    r = 0.5 * irb_cell.config.peg_diameter_m
    _place(run, x=-5e-6, depth=0.02, tilt_y=theta)
    capsule = _distance(irb_cell, data, "peg", "wall_0")
    cylinder = _distance(irb_cell, data, "peg_side", "wall_0")
    assert cylinder - capsule == pytest.approx(r * (1 - math.cos(theta)), abs=2e-9)


@pytest.mark.parametrize("k", [1.0, 2.0])
def test_the_cylinder_side_reallocates_friction_as_eq9(irb_cell, k, monkeypatch):
    # Beyond the capsule's tilt the cylinder carries the side: it must give Eq. 9 and Eq. 6.
    staged = []

    def cylinder(self, *pose):  # the cylinder, wherever the peg is
        staged.append(pose)
        return False, False, True

    monkeypatch.setattr(ContactStages, "stage", cylinder)
    result = screw_slide(irb_cell, k)
    assert staged  # (the slide's run staged its pairs by the rule above)
    assert result.mu_a / MU == pytest.approx(1 / math.sqrt(1 + k * k), rel=0.03)
    assert result.tangential_n / result.axial_n == pytest.approx(k, rel=0.03)
