"""Measurements of a built cell: clearance, contact penetration, Pinocchio/MuJoCo agreement.

These are the numbers `screwbench cell --check` prints and the tests compare with closed-form
values. They place the arm kinematically (IK, then `mj_forward`) or let it settle under its
servos, in a run's state of their own where the contact stages matter (`cell.run_state`);
nothing here changes the cell's model.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import mujoco
import numpy as np
import pinocchio as pin

from screwbench.cell.handle import Cell
from screwbench.cell.run_state import RunState


def place_tool(run: RunState, T_world_tool: np.ndarray) -> np.ndarray:
    """Put the run's arm where the nominal tool frame is at `T_world_tool`, servos holding it
    there, and its contact stages set for where the peg now is.

    Returns:
        The joint positions (rad).
    """
    cell, model, data = run.cell, run.model, run.data
    q = cell.kinematics.solve_ik(T_world_tool, cell.q_home)
    cell.hold_joints(data, q)
    mujoco.mj_kinematics(model, data)
    run.stage_contacts()  # the contacts of a chamfered peg depend on where it is
    mujoco.mj_forward(model, data)
    return q


def peg_wall_distance(cell: Cell, data: mujoco.MjData, distmax: float = 1e-3) -> float:
    """Smallest signed distance (m) between the peg's force-bearing surface and the hole.

    That is `mj_geomDistance` of the peg and hole geoms minus the contact margin (contacts act
    from the margin on, see `ContactConfig.margin_m`).
    """
    margin = cell.config.contact.margin_m
    return (
        min(
            float(mujoco.mj_geomDistance(cell.model, data, cell.peg_geom, int(g), distmax, None))
            for g in cell.hole_geom_ids
        )
        - margin
    )


def radial_clearance_m(
    run: RunState,
    azimuth_rad: float,
    depth_m: float = 0.01,
    probe_offset_m: float = 0.0,
) -> float:
    """Radial clearance of the bore in direction `azimuth_rad` (hole frame), measured in
    `run`.

    The peg is placed `probe_offset_m` off the axis towards `azimuth_rad`; the clearance is
    that offset plus the peg's distance to the wall.
    """
    cell = run.cell
    u = np.array([math.cos(azimuth_rad), math.sin(azimuth_rad)])
    T = cell.T_world_hole @ _translation(probe_offset_m * u[0], probe_offset_m * u[1], depth_m)
    place_tool(run, T)
    return probe_offset_m + peg_wall_distance(cell, run.data)


@dataclass(frozen=True)
class PenetrationResult:
    """Outcome of a side-load probe.

    Attributes:
        side_load_n: the applied lateral force.
        max_penetration_m: deepest contact penetration over the hold.
        wall_normal_force_n: normal force summed over peg/wall contacts at the end.
    """

    side_load_n: float
    max_penetration_m: float
    wall_normal_force_n: float


def side_load_penetration(
    cell: Cell,
    side_load_n: float,
    depth_m: float = 0.015,
    azimuth_rad: float = 0.0,
    hold_s: float = 0.4,
) -> PenetrationResult:
    """Press the inserted peg sideways with `side_load_n` (applied at its tip) and measure.

    The servos hold the peg on the hole axis; the load, ramped up over the first half of
    `hold_s` (a load that builds, as contact forces do: a step of 100 N on the 0.15 kg peg
    behind its gripper spring would slam it into the wall at ~0.2 m/s), pushes it through the
    clearance against the wall, which must then carry it with micrometre penetration.
    """
    run = RunState(cell)
    m, data = run.model, run.data
    place_tool(run, cell.T_world_hole @ _translation(0, 0, depth_m))
    u_world = cell.T_world_hole[:3, :3] @ np.array(
        [math.cos(azimuth_rad), math.sin(azimuth_rad), 0.0]
    )
    deepest, normal = 0.0, 0.0
    steps = int(round(hold_s / m.opt.timestep))
    for i in range(steps):
        force = side_load_n * min(1.0, 2.0 * i / steps) * u_world
        lever = data.site_xpos[cell.tool_site] - data.xipos[cell.peg_body]
        data.xfrc_applied[cell.peg_body, :3] = force
        data.xfrc_applied[cell.peg_body, 3:] = np.cross(lever, force)
        mujoco.mj_step(m, data)
        if i > steps // 2:
            for c in data.contact[: data.ncon]:
                if c.geom1 in cell.peg_geoms or c.geom2 in cell.peg_geoms:
                    deepest = max(deepest, c.includemargin - c.dist)
    f6 = np.zeros(6)
    for j, c in enumerate(data.contact[: data.ncon]):
        if c.geom1 in cell.peg_geoms or c.geom2 in cell.peg_geoms:
            mujoco.mj_contactForce(m, data, j, f6)
            normal += f6[0]
    return PenetrationResult(side_load_n, deepest, normal)


@dataclass(frozen=True)
class AgreementResult:
    """Largest Pinocchio/MuJoCo differences over random configurations.

    Attributes:
        position_m: tool position difference.
        rotation_rad: tool orientation difference (angle of R_pin^T R_mj).
        jacobian_mj: largest |J_pin - J_mujoco| (mj_jacSite, world-aligned).
        jacobian_fd: largest |J_pin - J_finite_difference| (local frame, mj_integratePos).
    """

    position_m: float
    rotation_rad: float
    jacobian_mj: float
    jacobian_fd: float


def kinematic_agreement(
    cell: Cell, samples: int = 100, seed: int = 0, fd_step: float = 1e-6
) -> AgreementResult:
    """Compare Pinocchio's tool pose and Jacobian with MuJoCo's at random configurations."""
    m = cell.model
    data = mujoco.MjData(m)
    kin = cell.kinematics
    rng = np.random.default_rng(seed)
    lo, hi = kin.lower_rad, kin.upper_rad
    worst = np.zeros(4)
    jac_p, jac_r = np.zeros((3, m.nv)), np.zeros((3, m.nv))
    for _ in range(samples):
        q = rng.uniform(lo, hi)
        data.qpos[cell.qpos_adr] = q
        mujoco.mj_kinematics(m, data)
        mujoco.mj_comPos(m, data)
        T_pin = kin.T_world_tool(q)
        T_mj = cell.T_world_site(data, cell.tool_site)
        dp = np.abs(T_pin[:3, 3] - T_mj[:3, 3]).max()
        dr = np.linalg.norm(pin.log3(T_pin[:3, :3].T @ T_mj[:3, :3]))
        mujoco.mj_jacSite(m, data, jac_p, jac_r, cell.tool_site)
        J_mj = np.vstack([jac_p, jac_r])[:, cell.dof_adr]
        dj = np.abs(kin.tool_jacobian(q, "world_aligned") - J_mj).max()
        # Finite differences of the MuJoCo site pose, local frame: log(T^-1 T(q + e_i h)) / h.
        J_fd = np.zeros((6, 6))
        qpos0 = data.qpos.copy()
        for i in range(6):
            qpos = qpos0.copy()
            dq = np.zeros(m.nv)
            dq[cell.dof_adr[i]] = fd_step
            mujoco.mj_integratePos(m, qpos, dq, 1.0)
            data.qpos[:] = qpos
            mujoco.mj_kinematics(m, data)
            T_i = cell.T_world_site(data, cell.tool_site)
            J_fd[:, i] = pin.log6(np.linalg.solve(T_mj, T_i)).vector / fd_step
        data.qpos[cell.qpos_adr] = q
        dfd = np.abs(kin.tool_jacobian(q, "local") - J_fd).max()
        worst = np.maximum(worst, [dp, dr, dj, dfd])
    return AgreementResult(*worst)


def _translation(x: float, y: float, z: float) -> np.ndarray:
    T = np.eye(4)
    T[:3, 3] = [x, y, z]
    return T


LEGACY_SERVO_HZ = 20.0  # the cell before the compliance chain: kp = I (2 pi 20 Hz)^2


def legacy_tcp_stiffness(cell: Cell) -> np.ndarray:
    """K_tcp of this arm as the cell had it before the compliance chain (for comparison):
    joint servos of 20 Hz bandwidth on the physical inertia at home (kp = M_ii w^2), the peg
    rigid on the flange."""
    m, data = cell.model, cell.make_data()
    mujoco.mj_forward(m, data)
    M = np.zeros((m.nv, m.nv))
    mujoco.mj_fullM(m, data, M)
    physical = np.diag(M)[cell.dof_adr] - m.dof_armature[cell.dof_adr]
    physical += np.array(cell.profile.armature_kgm2)  # mass scaling taken out
    kp = physical * (2 * math.pi * LEGACY_SERVO_HZ) ** 2
    J = cell.kinematics.tool_jacobian(cell.q_home, "local")
    return np.linalg.inv(J @ np.diag(1.0 / kp) @ J.T)


def chain_modes_hz(cell: Cell) -> np.ndarray:
    """Natural frequencies (Hz) of the arm and tool about home: joint and tool springs
    against M(q) with the mass scaling (`QuasiStatic`) included."""
    import scipy.linalg

    m, data = cell.model, cell.make_data()
    mujoco.mj_forward(m, data)
    M = np.zeros((m.nv, m.nv))
    mujoco.mj_fullM(m, data, M)
    K = np.diag(m.jnt_stiffness[m.dof_jntid]).astype(float)
    K[cell.dof_adr, cell.dof_adr] += m.actuator_gainprm[cell.actuator_ids, 0]
    if cell.grip_actuator is not None:  # the grasp's torsion, a servo below its slip
        dof = m.jnt_dofadr[m.actuator_trnid[cell.grip_actuator, 0]]
        K[dof, dof] += m.actuator_gainprm[cell.grip_actuator, 0]
    w2 = scipy.linalg.eigh(K, M, eigvals_only=True)
    modes_hz: np.ndarray = np.sqrt(np.maximum(w2, 0.0)) / (2 * math.pi)
    return modes_hz
