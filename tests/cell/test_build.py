"""The built cell (`cell.build`): clearance, penetration, bad input, warnings, the MJCF export."""

from __future__ import annotations

import dataclasses
import math

import mujoco
import numpy as np
import pytest

from conftest import cached_cell
from screwbench import CellConfig, ConfigError, SensorConfig, build_cell
from screwbench.cell.error_control import TRIP_M
from screwbench.cell.probe import radial_clearance_m, side_load_penetration
from screwbench.cell.run_state import RunState
from screwbench.robots import ROBOT_NAMES
from screwbench.sim.validity import penetration_limit_m

CLEARANCE_M = 20e-6


def test_centred_peg_has_the_nominal_clearance(irb_cell):
    assert radial_clearance_m(RunState(irb_cell), 0.0) == pytest.approx(CLEARANCE_M, abs=1e-6)


@pytest.mark.parametrize("k", range(16))
def test_clearance_in_every_direction(irb_cell, k):
    # 8 principal directions and the 8 between them, with the peg 15 um off the axis.
    # Closed form for a round peg in a regular N-gon whose inscribed circle is the bore:
    # measured = s + (c - s cos(phi)), phi the angle to the nearest face normal.
    run = RunState(irb_cell)
    azimuth = k * math.pi / 8 + (math.pi / 32 if k % 2 else 0.0)
    s = 15e-6
    n = irb_cell.config.hole_facets
    phi = abs((azimuth + math.pi / n) % (2 * math.pi / n) - math.pi / n)
    expected = s + CLEARANCE_M - s * math.cos(phi)
    measured = radial_clearance_m(run, azimuth, probe_offset_m=s)
    assert measured == pytest.approx(expected, abs=1e-8)
    assert measured == pytest.approx(CLEARANCE_M, abs=1e-6)


def test_peg_beyond_the_clearance_is_in_contact(irb_cell):
    run = RunState(irb_cell)
    data = run.data
    radial_clearance_m(run, 0.3, probe_offset_m=30e-6)
    mujoco.mj_collision(run.model, data)
    pegs = [c for c in data.contact[: data.ncon] if irb_cell.peg_geom in (c.geom1, c.geom2)]
    assert pegs and min(c.dist for c in pegs) == pytest.approx(-10e-6, abs=1e-6)


@pytest.mark.parametrize("load_n", [10.0, 100.0])
def test_side_load_penetration_stays_below_the_validity_limit(irb_cell, load_n):
    result = side_load_penetration(irb_cell, load_n)
    # a side load spread over the wall's contact points stays within the error control's
    # trip (2 um), below the validity limit (a wedge's single point at 200 N: 3.5 um)
    assert result.max_penetration_m < TRIP_M < penetration_limit_m()
    # The wall carries the load less what the arm takes for pushing the tip through the
    # clearance: between the tip's lateral stiffness with its tilt free (1 / C_xx) and with
    # its tilt held (K_xx), both from the cell's K_tcp, times the 20 um.
    K = irb_cell.tcp_stiffness()
    arm_share_n = load_n - result.wall_normal_force_n
    assert CLEARANCE_M / np.linalg.inv(K)[0, 0] < arm_share_n < CLEARANCE_M * K[0, 0]


def test_chamfer_and_bore_geometry(irb_cell):
    m, cfg = irb_cell.model, irb_cell.config
    data = irb_cell.make_data()
    R, a, b = 0.5 * cfg.hole_diameter_m, cfg.hole_chamfer_angle_rad, cfg.hole_edge_radius_m
    ledge = 50e-6
    T = irb_cell.T_world_hole

    def in_hole(p):
        return np.linalg.solve(T, np.r_[p, 1.0])[:3]

    # The edge round: its centre line lies b from the bore (rho = R) and b from the chamfer
    # plane rho cos a + z sin a = (R + ledge) cos a, on the material side (closed form).
    z_e = ((ledge - b) * math.cos(a) + b) / math.sin(a)
    for i in range(cfg.hole_facets):
        g = m.geom(f"wall_{i}").id
        centre = in_hole(data.geom_xpos[g])
        assert np.hypot(centre[0], centre[1]) - m.geom_size[g][0] == pytest.approx(R, abs=1e-12)
        assert centre[2] - m.geom_size[g][2] == pytest.approx(z_e, abs=1e-12)  # bore from z_e
        assert centre[2] + m.geom_size[g][2] == pytest.approx(cfg.hole_depth_m, abs=1e-12)
        e = m.geom(f"edge_{i}").id
        axis = in_hole(data.geom_xpos[e])
        rho, z = np.hypot(axis[0], axis[1]), axis[2]
        assert m.geom_size[e][0] == pytest.approx(b)
        assert rho - R == pytest.approx(b, abs=1e-12) and z == pytest.approx(z_e, abs=1e-12)
        to_chamfer = (rho * math.cos(a) + z * math.sin(a)) - (R + ledge) * math.cos(a)
        assert to_chamfer == pytest.approx(b, abs=1e-9)


@pytest.mark.parametrize(
    "change,param",
    [
        (dict(hole_diameter_m=0.02990), "cell.hole_diameter_mm"),
        (dict(peg_diameter_m=-0.03), "cell.peg_diameter_mm"),
        (dict(hole_depth_m=0.0), "cell.hole_depth_mm"),
        (dict(hole_facets=30), "cell.hole_facets"),
        (dict(friction=-0.1), "cell.friction"),
        (dict(sensor=SensorConfig(mass_kg=0.0)), "sensor.mass_kg"),
    ],
)
def test_bad_parameters_are_typed_one_line_errors(change, param):
    with pytest.raises(ConfigError) as err:
        build_cell(dataclasses.replace(CellConfig(), **change))
    assert err.value.param == param
    assert str(err.value).startswith(param + ": ") and "\n" not in str(err.value)


def test_hole_smaller_than_peg_names_the_fit():
    with pytest.raises(ConfigError, match="clearance fit"):
        build_cell(CellConfig(hole_diameter_m=0.0299))


@pytest.mark.parametrize("robot", ROBOT_NAMES)
def test_scene_runs_one_second_of_random_targets_without_warnings(robot):
    cell = cached_cell(CellConfig(robot=robot))
    m = cell.model
    data = cell.make_data()
    rng = np.random.default_rng(3)
    period = int(round(0.1 / m.opt.timestep))
    for i in range(int(round(1.0 / m.opt.timestep))):
        if i % period == 0:
            data.ctrl[cell.actuator_ids] = cell.q_home + rng.uniform(-0.05, 0.05, 6)
        mujoco.mj_step(m, data)
    assert [w.number for w in data.warning] == [0] * len(data.warning)
    assert np.all(np.isfinite(data.qpos)) and np.all(np.isfinite(data.qacc))


def test_exported_xml_recompiles_to_the_same_model(irb_cell, tmp_path):
    path = tmp_path / "cell.xml"
    path.write_text(irb_cell.spec.to_xml())
    model = mujoco.MjModel.from_xml_path(str(path))
    assert (model.nbody, model.ngeom, model.npair, model.nu) == (
        irb_cell.model.nbody,
        irb_cell.model.ngeom,
        irb_cell.model.npair,
        irb_cell.model.nu,
    )
    np.testing.assert_allclose(model.body_mass, irb_cell.model.body_mass)
