"""The F/T reader: tool-load tare in any pose, external forces read back, signal chain."""

from __future__ import annotations

import dataclasses
import math

import mujoco
import numpy as np
import pytest

from conftest import cached_cell
from screwbench import SensorConfig, WrenchReader
from screwbench.cell.probe import place_tool
from screwbench.cell.run_state import RunState
from screwbench.cell.sensor import raw_to_tool


def _settle(cell, data, seconds):
    for _ in range(int(round(seconds / cell.model.opt.timestep))):
        mujoco.mj_step(cell.model, data)


def _tilted_pose(cell, k):
    """Five poses around the work point, tool tilted up to 30 deg about different axes."""
    T = cell.T_world_hole_nominal.copy()
    T[:3, 3] += [0.0, 0.02 * k - 0.04, 0.06]  # above the hole block, clear of it
    axis = np.array([math.cos(k), math.sin(k), 0.0])
    angle = math.radians(7.5 * k)
    quat = np.zeros(4)
    mujoco.mju_axisAngle2Quat(quat, axis, angle)
    R = np.zeros(9)
    mujoco.mju_quat2Mat(R, quat)
    T[:3, :3] = R.reshape(3, 3) @ T[:3, :3]
    return T


def test_raw_reading_is_parent_on_child(irb_cell):
    # At rest with the tool pointing down the housing holds up what hangs below the gauges
    # (the sensor's tool side, the gripper, the peg): +m g along world z.
    data = irb_cell.make_data()
    _settle(irb_cell, data, 0.3)
    R = data.site_xmat[irb_cell.ft_site].reshape(3, 3)
    raw_world = R @ data.sensordata[irb_cell.force_adr : irb_cell.force_adr + 3]
    below = irb_cell.model.site_bodyid[irb_cell.ft_site]
    weight = irb_cell.model.body_subtreemass[below] * 9.81
    np.testing.assert_allclose(raw_world, [0, 0, weight], atol=1e-3)


@pytest.mark.parametrize("k", range(5))
def test_compensated_wrench_is_zero_at_rest_in_any_pose(irb_cell, k):
    run = RunState(irb_cell)
    data = run.data
    place_tool(run, _tilted_pose(irb_cell, k))
    _settle(irb_cell, data, 0.5)
    wrench = irb_cell.read_wrench(data, irb_cell.wrench_reader())
    assert np.abs(wrench[:3]).max() < 0.05
    assert np.abs(wrench[3:]).max() < 0.005


@pytest.mark.parametrize("force_tool", [(5.0, 0.0, 0.0), (0.0, -8.0, 0.0), (3.0, 4.0, -20.0)])
def test_external_force_at_the_tip_is_read_back(irb_cell, force_tool):
    run = RunState(irb_cell)
    data = run.data
    place_tool(run, _tilted_pose(irb_cell, 2))
    reader = irb_cell.wrench_reader()
    R_world_tool = data.site_xmat[irb_cell.tool_site].reshape(3, 3)
    force_world = R_world_tool @ np.array(force_tool)
    for _ in range(int(round(1.0 / irb_cell.model.opt.timestep))):
        lever = data.site_xpos[irb_cell.tool_site] - data.xipos[irb_cell.peg_body]
        data.xfrc_applied[irb_cell.peg_body, :3] = force_world
        data.xfrc_applied[irb_cell.peg_body, 3:] = np.cross(lever, force_world)
        mujoco.mj_step(run.model, data)
    wrench = irb_cell.read_wrench(data, reader)
    # The tool frame moved a little under the load: compare in the frame it has now.
    R_now = data.site_xmat[irb_cell.tool_site].reshape(3, 3)
    expected = R_now.T @ force_world
    assert np.linalg.norm(wrench[:3] - expected) <= 0.01 * np.linalg.norm(expected)
    assert np.abs(wrench[3:]).max() < 1e-3  # applied at the tip: no moment about it


def _reader(**kwargs) -> WrenchReader:
    return WrenchReader(
        SensorConfig.ideal(**kwargs),
        tool_mass_kg=0.0,
        tool_com_site_m=np.zeros(3),
        T_site_tool=np.eye(4),
        sample_period_s=0.001,
        gravity_world=np.zeros(3),
    )


def test_reader_flips_sign_and_moves_moments_to_the_point():
    T = np.eye(4)
    T[2, 3] = 0.1  # tool frame 0.1 m below the site along z
    reader = WrenchReader(SensorConfig.ideal(), 0.0, np.zeros(3), T, 0.001, np.zeros(3))
    # Parent on child (1, 0, 0) N at the site: environment on peg is (-1, 0, 0) N; about a
    # point 0.1 m down z its moment is r x F with r = site - point = (0, 0, -0.1).
    wrench = reader.read(np.array([1.0, 0, 0]), np.zeros(3), np.eye(3))
    np.testing.assert_allclose(wrench[:3], [-1, 0, 0])
    np.testing.assert_allclose(wrench[3:], np.cross([0, 0, -0.1], [-1, 0, 0]), atol=1e-15)


def test_a_set_bias_moves_the_reading_by_its_raw_to_tool_columns():
    """What `calibration.start.bias_start` inverts: a raw-channel bias b (site frame)
    moves the reader's tool-frame wrench by `raw_to_tool` b, here the closed form of the test
    above: a raw (0.3, 0, 0.7) N reads (-0.3, 0, -0.7) N and r x F about the point."""
    T = np.eye(4)
    T[2, 3] = 0.1
    bias = dataclasses.replace(SensorConfig.ideal(), bias_n=(0.3, 0.0, 0.7))
    reader = WrenchReader(bias, 0.0, np.zeros(3), T, 0.001, np.zeros(3))
    ideal = WrenchReader(SensorConfig.ideal(), 0.0, np.zeros(3), T, 0.001, np.zeros(3))
    raw = np.array([0.2, -0.1, 1.0])
    moved = reader.read(raw, np.zeros(3), np.eye(3)) - ideal.read(raw, np.zeros(3), np.eye(3))
    force = np.array([-0.3, 0.0, -0.7])
    np.testing.assert_allclose(moved, [*force, *np.cross([0, 0, -0.1], force)], atol=1e-12)
    np.testing.assert_allclose(moved, raw_to_tool(T) @ [0.3, 0, 0.7, 0, 0, 0], atol=1e-12)


def test_reader_tares_the_tool_weight():
    reader = WrenchReader(
        SensorConfig.ideal(), 2.0, np.array([0, 0, 0.05]), np.eye(4), 0.001, np.array([0, 0, -9.81])
    )
    R = np.eye(3)  # site frame = world
    raw_force = np.array([0, 0, 2.0 * 9.81])  # housing holds the tool up
    assert np.abs(reader.read(raw_force, np.zeros(3), R)).max() < 1e-12


def test_saturation_clips_each_channel():
    reader = _reader(force_range_n=10.0, torque_range_nm=1.0)
    wrench = reader.read(np.array([50.0, -3.0, 0.0]), np.array([0.0, 0.0, 5.0]), np.eye(3))
    np.testing.assert_allclose(wrench, [-10.0, 3.0, 0.0, 0.0, 0.0, -1.0])
    assert reader.saturated


def test_noise_is_seeded_and_has_the_configured_spread():
    a, b = _reader(force_noise_n=0.2, seed=5), _reader(force_noise_n=0.2, seed=5)
    samples_a = np.array([a.read(np.zeros(3), np.zeros(3), np.eye(3)) for _ in range(4000)])
    samples_b = np.array([b.read(np.zeros(3), np.zeros(3), np.eye(3)) for _ in range(4000)])
    np.testing.assert_array_equal(samples_a, samples_b)
    assert samples_a[:, :3].std() == pytest.approx(0.2, rel=0.05)
    assert np.all(samples_a[:, 3:] == 0)


def test_low_pass_step_response_is_first_order():
    cutoff, dt = 20.0, 0.001
    reader = _reader(cutoff_hz=cutoff)
    reader.read(np.zeros(3), np.zeros(3), np.eye(3))
    tau = 1 / (2 * math.pi * cutoff)
    alpha = dt / (tau + dt)
    for n in range(1, 30):
        fx = -reader.read(np.array([1.0, 0, 0]), np.zeros(3), np.eye(3))[0]
        assert fx == pytest.approx(1 - (1 - alpha) ** n, rel=1e-12)


def test_quantisation_rounds_each_channel_to_its_step():
    reader = _reader(force_lsb_n=0.032, torque_lsb_nm=0.0029)
    wrench = reader.read(np.array([0.05, -0.015, 1.0]), np.array([0.004, 0.0, -0.0016]), np.eye(3))
    # counts: round(0.05 / 0.032) = 2, round(-0.015 / 0.032) = 0, round(1 / 0.032) = 31, ...
    np.testing.assert_allclose(wrench[:3], [-0.064, 0.0, -0.992], atol=1e-12)
    np.testing.assert_allclose(wrench[3:], [-0.0029, 0.0, 0.0029], atol=1e-12)


def test_a_channel_of_step_zero_is_not_quantised_when_the_others_are():
    reader = _reader(force_lsb_n=0.032, torque_lsb_nm=0.0)
    wrench = reader.read(np.array([0.05, 0.0, 0.0]), np.array([0.0123, -0.4567, 0.0]), np.eye(3))
    np.testing.assert_allclose(wrench[0], -0.064, atol=1e-12)  # two counts of 0.032
    np.testing.assert_allclose(wrench[3:5], [-0.0123, 0.4567], atol=1e-12)  # as they are


def test_bias_and_drift_are_drawn_per_run_and_grow_linearly():
    a = _reader(bias_sd_n=0.03, drift_sd_n_s=0.002, seed=3)
    b = _reader(bias_sd_n=0.03, drift_sd_n_s=0.002, seed=3)
    other = _reader(bias_sd_n=0.03, drift_sd_n_s=0.002, seed=4)
    zero = np.zeros(6)
    w0, w10 = a.read_raw(zero, np.eye(3), 0.0), a.read_raw(zero, np.eye(3), 10.0)
    np.testing.assert_array_equal(w0, b.read_raw(zero, np.eye(3), 0.0))  # seeded
    assert not np.allclose(w0, other.read_raw(zero, np.eye(3), 0.0))
    np.testing.assert_allclose((w10 - w0)[:3], -10.0 * a.drift[:3], atol=1e-12)  # sign: env
    # Over many runs the draws have the configured spread.
    draws = np.array(
        [_reader(bias_sd_n=0.03, drift_sd_n_s=0.002, seed=s).bias[:3] for s in range(400)]
    )
    assert draws.std() == pytest.approx(0.03, rel=0.1)


def test_the_controller_sees_samples_at_the_sensor_rate_and_latency(irb_cell):
    # A step of 5 N on the peg at t0: the sampled reading holds its last value between samples
    # (250 Hz: 4 ms) and shows the step only after the latency (4 ms) has passed.
    cfg = dataclasses.replace(
        irb_cell.config,
        sensor=dataclasses.replace(irb_cell.config.sensor, sample_rate_hz=250.0, latency_s=0.004),
        timestep_s=0.001,
    )
    cell = cached_cell(cfg)
    run = RunState(cell)
    data = run.data
    place_tool(run, _tilted_pose(cell, 0))
    _settle(cell, data, 0.3)
    adr = cell.force_adr
    before, t0 = data.sensordata[adr : adr + 3].copy(), data.time
    seen = []
    for _ in range(16):
        data.xfrc_applied[cell.peg_body, :3] = [5.0, 0.0, 0.0]
        mujoco.mj_step(cell.model, data)
        seen.append((data.time - t0, np.linalg.norm(data.sensordata[adr : adr + 3] - before)))
    early = [v for t, v in seen if t < 0.004 - 1e-9]
    assert max(early) < 0.5  # nothing of the 5 N before the latency
    changes = [t for (t, v), (_, u) in zip(seen[1:], seen[:-1], strict=True) if abs(v - u) > 1e-9]
    assert all(
        abs(round(c / 0.004) * 0.004 - c) < 1.5e-3 for c in changes
    )  # new values only at sample instants (MuJoCo's interval; within one timestep)
