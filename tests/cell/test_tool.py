"""The compliance chain (`cell.tool`): K_tcp measured in the simulation against
`Cell.tcp_stiffness`, the mass scaling, a rigid tool."""

from __future__ import annotations

import dataclasses

import mujoco
import numpy as np
import pytest

from conftest import cached_cell
from screwbench import CellConfig
from screwbench.cell.config import QuasiStatic
from screwbench.cell.probe import chain_modes_hz, place_tool
from screwbench.cell.run_state import RunState


def _tip_deflection(cell, wrench_world: np.ndarray, hold_s: float = 1.5):
    """Settled (dx, dtheta) of the tip, world-aligned, under `wrench_world` applied at the tip,
    minus the settled pose without it (same servo set-points, gravity included in both); and
    the joint set-point it was held at."""
    poses = []
    for w in (np.zeros(6), wrench_world):
        run = RunState(cell)
        data = run.data
        T = cell.T_world_hole_nominal.copy()
        T[:3, 3] += [0.0, 0.0, 0.05]  # free space above the hole (world z up)
        q = place_tool(run, T)
        for i in range(int(hold_s / cell.model.opt.timestep)):
            ramp = min(1.0, 4.0 * i * cell.model.opt.timestep / hold_s)
            lever = data.site_xpos[cell.tool_site] - data.xipos[cell.peg_body]
            data.xfrc_applied[cell.peg_body, :3] = ramp * w[:3]
            data.xfrc_applied[cell.peg_body, 3:] = ramp * (w[3:] + np.cross(lever, w[:3]))
            mujoco.mj_step(run.model, data)
        poses.append(
            (data.site_xpos[cell.tool_site].copy(), data.site_xmat[cell.tool_site].reshape(3, 3))
        )
    (p0, R0), (p1, R1) = poses
    rotvec = np.zeros(3)
    quat = np.zeros(4)
    mujoco.mju_mat2Quat(quat, (R1 @ R0.T).ravel())
    mujoco.mju_quat2Vel(rotvec, quat, 1.0)
    return np.r_[p1 - p0, rotvec], q


@pytest.mark.parametrize(
    "wrench", [(20.0, 0, 0, 0, 0, 0), (0, 0, -30.0, 0, 0, 0), (0, 0, 0, 0, 0, 0.5)]
)
def test_the_simulated_tip_yields_as_tcp_stiffness_says(irb_cell, wrench):
    w = np.array(wrench, float)
    measured, q = _tip_deflection(irb_cell, w)
    predicted = irb_cell.tcp_compliance(q, "world_aligned") @ w
    big = np.abs(predicted) > 0.05 * np.abs(predicted).max()
    np.testing.assert_allclose(measured[big], predicted[big], rtol=0.03)


def test_mass_scaling_leaves_the_static_stiffness_and_sets_the_modes(irb_cell):
    def with_scaling(**hz):
        qs = QuasiStatic(**{"tool_hz": None, "tool_torsion_hz": None, "arm_hz": None,
                            "axis6_hz": None, **hz})  # fmt: skip
        return cached_cell(dataclasses.replace(irb_cell.config, quasi_static=qs))

    physical = with_scaling()
    heavy = with_scaling(tool_hz=20.0, tool_torsion_hz=20.0, arm_hz=25.0, axis6_hz=25.0)
    for cell in (irb_cell, heavy):
        np.testing.assert_allclose(cell.tcp_stiffness(), physical.tcp_stiffness(), rtol=1e-12)
    w = np.array([20.0, 0, 0, 0, 0, 0])
    np.testing.assert_allclose(
        _tip_deflection(heavy, w)[0][:3], _tip_deflection(physical, w)[0][:3], rtol=0.02, atol=1e-8
    )
    assert chain_modes_hz(heavy).max() < 1.05 * 25.0  # every mode at 20-26 Hz
    assert chain_modes_hz(physical).max() > 400.0  # the gripper and sensor springs, bare peg
    # the default is the physical inertia (no mass scaling)
    np.testing.assert_allclose(chain_modes_hz(irb_cell), chain_modes_hz(physical), rtol=1e-9)


def test_a_torque_beyond_the_grasp_turns_the_peg_in_the_fingers(irb_cell):
    """Below the grasp's friction torque the torsion is the spring's; beyond it the peg turns
    in the fingers and the torque the grasp holds stays at its limit (an elastic-perfectly-
    plastic grasp)."""
    limit = irb_cell.config.tool.grip_torque_nm
    w_held = np.array([0, 0, 0, 0, 0, 0.5 * limit])
    held, q = _tip_deflection(irb_cell, w_held)
    slipped, _ = _tip_deflection(irb_cell, 3.0 * w_held)
    predicted = irb_cell.tcp_compliance(q, "world_aligned") @ w_held
    assert held[5] == pytest.approx(predicted[5], rel=0.03)  # elastic: the chain's compliance
    assert abs(slipped[5]) > 20 * abs(held[5])  # turned on: no elastic equilibrium


def test_a_rigid_tool_leaves_only_the_joints(irb_cell):
    rigid = cached_cell(
        dataclasses.replace(
            irb_cell.config, tool=dataclasses.replace(irb_cell.config.tool, rigid=True)
        )
    )
    K_chain, K_joints = irb_cell.tcp_stiffness(), rigid.tcp_stiffness()
    # In series the chain is softer than its joints alone, in every direction.
    assert np.all(np.linalg.eigvalsh(np.linalg.inv(K_chain) - np.linalg.inv(K_joints)) > 0)
    assert CellConfig().tool.rigid is False
