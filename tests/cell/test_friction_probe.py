"""Friction reallocation under a screw twist (Eq. 6-10) emerges from the contact model.

The physics test of the project: forces come from the F/T sensor reader only, and are compared
with the closed forms mu_a / mu = 1 / sqrt(1 + k^2) and f_t / f_a = k (k = r / h).
"""

from __future__ import annotations

import math

import numpy as np
import pytest

from conftest import cached_cell
from screwbench import CellConfig
from screwbench.cell.friction_probe import screw_slide

MU = 0.15


@pytest.mark.parametrize("k", [0.3, 0.6, 1.0, 2.0, 4.0])
def test_screw_twist_reallocates_friction_as_eq9(irb_cell, k):
    result = screw_slide(irb_cell, k)
    assert result.slip_ratio == pytest.approx(k, rel=0.01)  # the twist really was r/h = k
    assert result.mu_a / MU == pytest.approx(1 / math.sqrt(1 + k * k), rel=0.03)
    assert result.tangential_n / result.axial_n == pytest.approx(k, rel=0.03)
    assert result.fz_n < 0  # friction opposes insertion


def test_linear_slide_gives_the_coulomb_coefficient(irb_cell):
    result = screw_slide(irb_cell, 0.0)
    assert result.mu_a == pytest.approx(MU, rel=0.03)
    assert result.tangential_n < 1e-3 * result.axial_n


@pytest.mark.xfail(
    strict=True,
    reason="a pyramidal cone does not follow Eq. 9: its facets "
    "split friction along fixed directions, not along the slip; this is why "
    "the cell uses cone='elliptic'",
)
@pytest.mark.parametrize("k", [0.6, 2.0])
def test_pyramidal_cone_misses_eq9(k):
    cell = cached_cell(CellConfig(cone="pyramidal", friction_anisotropy=1.0))
    result = screw_slide(cell, k)
    assert result.mu_a / MU == pytest.approx(1 / math.sqrt(1 + k * k), rel=0.03)
    assert result.tangential_n / result.axial_n == pytest.approx(k, rel=0.03)


@pytest.mark.parametrize("k", [1.0, 2.0])
def test_reciprocating_stroke_keeps_eq9(irb_cell, k):
    # Eq. 42 reverses the spin every motion step; the friction must turn with the slip at
    # each reversal, or the mean axial friction drifts from Eq. 9 (1 mm strokes at 1 mm/s).
    result = screw_slide(irb_cell, k, speed_m_s=1e-3, slide_m=3e-3, motion_step_m=1e-3)
    assert result.mu_a / MU == pytest.approx(1 / math.sqrt(1 + k * k), rel=0.03)


@pytest.mark.parametrize("azimuth_deg", [0, 30, 45, 60, 90, 135, 200, 290])
def test_anisotropic_mu_lies_along_the_lay_at_every_azimuth(azimuth_deg):
    # MuJoCo picks a contact's first tangent from its normal's world direction, so on a bore
    # it is circumferential on some facets and axial on others: every pair must carry mu * a
    # along whichever tangent is the circumferential one.
    import mujoco

    from screwbench.cell.motion import press_against_wall
    from screwbench.cell.run_state import RunState

    a = 0.9
    cell = cached_cell(CellConfig(friction_anisotropy=a))
    run = RunState(cell)
    data = run.data
    press_against_wall(run, 20.0, 0.01, math.radians(azimuth_deg))
    for _ in range(200):
        mujoco.mj_step(run.model, data)
        run.stage_contacts()
    axis, centre = cell.T_world_hole[:3, 2], cell.T_world_hole[:3, 3]
    walls = [c for c in data.contact[: data.ncon] if c.geom1 in cell.peg_geoms]
    assert walls
    for c in walls:
        radial = c.pos - centre - ((c.pos - centre) @ axis) * axis
        circumferential = np.cross(axis, radial / np.linalg.norm(radial))
        _, t1, t2 = c.frame.reshape(3, 3)
        along, across = (0, 1) if abs(t1 @ circumferential) > abs(t2 @ circumferential) else (1, 0)
        assert max(abs(t1 @ circumferential), abs(t2 @ circumferential)) > 0.999
        assert c.friction[along] == pytest.approx(a * c.friction[across], rel=1e-9)


@pytest.mark.parametrize("anisotropy", [0.9, 1.1])
def test_anisotropic_friction_follows_the_orthotropic_law(anisotropy):
    # mu_t / mu_a = a: sliding at v_t / v_a = k gives f_t / f_a = a^2 k and
    # mu_a,eff = mu / sqrt(1 + (a k)^2) (maximum dissipation on the ellipse of friction).
    cell = cached_cell(CellConfig(friction_anisotropy=anisotropy))
    for k in (1.0, 2.0):
        result = screw_slide(cell, k)
        assert result.tangential_n / result.axial_n == pytest.approx(anisotropy**2 * k, rel=0.02)
        assert result.mu_a == pytest.approx(MU / math.sqrt(1 + (anisotropy * k) ** 2), rel=0.02)


def test_a_held_load_leaks_away_faster_at_a_finer_step_unless_the_friction_sticks():
    """Half of mu N along the axis of a peg pressed on the wall with 20 N: Coulomb friction
    holds it, and the sensor keeps reading the push. MuJoCo's regularised friction is a
    damper below saturation: the peg creeps and the push relaxes, at a speed
    (1 - d) / d f tau_f / (2 impratio m) that grows as the contact's impedance d falls, i.e.
    as its time constant (2 steps) shrinks ((1 - d) / d ~ m / (k tau^2): 16 times faster at a
    quarter of the step). The noslip pass (the default: one primal pass) holds the push at
    every step: a jam is then the friction's, not the step's (docs/robustness.md)."""
    import dataclasses

    from screwbench.cell.check import ideal_config
    from screwbench.cell.friction_probe import hold_creep

    config = ideal_config("irb1200_5_09")

    def held(timestep_s: float, noslip: int) -> tuple[float, float]:
        contact = dataclasses.replace(config.contact, noslip_iterations=noslip)
        cell = cached_cell(dataclasses.replace(config, timestep_s=timestep_s, contact=contact))
        return hold_creep(cell, hold_s=0.4)

    push_n = 0.5 * config.friction * 20.0
    for dt in (0.5e-3, 0.125e-3):
        speed, force = held(dt, 1)
        assert abs(speed) < 2e-6  # (under 0.2 % of Table 5's 1 mm/s)
        assert force > 0.9 * push_n
    coarse, fine = held(0.5e-3, 0)[1], held(0.125e-3, 0)[1]
    assert fine < 0.1 * push_n < coarse < 0.8 * push_n
