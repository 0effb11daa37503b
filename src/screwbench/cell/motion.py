"""Motion primitives of the cell's probes and benches: pure-force presses, ramped travel,
tool poses on the hole axis.

A pure force keeps a pressed peg parallel to the surface; a translation-only set-point would
also twist it through the arm's compliance coupling. Speeds are ramped: a step in speed would
shake a pressed peg off its wall, and MuJoCo's friction direction follows the acceleration
residual as well as the slip (docs/contact_model.md).
"""

from __future__ import annotations

import math

import numpy as np

from screwbench.cell.handle import Cell
from screwbench.cell.probe import place_tool
from screwbench.cell.run_state import RunState


def press_offset(cell: Cell, q: np.ndarray, force_world: np.ndarray) -> np.ndarray:
    """Set-point twist (world-aligned, at the tool) under which the servos push with a pure
    force `force_world` at the tool point: delta = C (F, 0), C the compliance of the joints,
    sensor and gripper in series (`Cell.tcp_compliance`).

    A pure force keeps the peg parallel to the wall; a translation-only set-point would also
    twist the peg through the arm's compliance coupling and wedge it in two-point contact.
    """
    twist: np.ndarray = cell.tcp_compliance(q, "world_aligned") @ np.r_[force_world, np.zeros(3)]
    return twist


def ramped_travel(t: float, speed: float, ramp_s: float) -> float:
    """Distance covered after time t at `speed`, the speed ramped up linearly over `ramp_s`
    (a step in speed would shake a pressed peg off its wall)."""
    if t <= 0.0:
        return 0.0
    if t < ramp_s:
        return 0.5 * speed * t * t / ramp_s
    return speed * (t - 0.5 * ramp_s)


def press_against_wall(
    run: RunState,
    normal_force_n: float,
    depth_m: float,
    azimuth_rad: float = 0.0,
) -> np.ndarray:
    """Place the run's peg on the hole axis at `depth_m` and set the servos to push it against
    the wall at `azimuth_rad` from the hole's +x axis (about its z) with a pure force of about
    `normal_force_n`.

    Returns:
        The set-point twist (world-aligned, at the tool) that produces the push.
    """
    cell = run.cell
    q = place_tool(run, screw_pose(cell, depth_m, 0.0))
    R_world_hole = cell.T_world_hole[:3, :3]
    direction = R_world_hole @ [math.cos(azimuth_rad), math.sin(azimuth_rad), 0.0]
    offset = press_offset(cell, q, normal_force_n * direction)
    cell.set_joint_targets(
        run.data, cell.kinematics.solve_ik(screw_pose(cell, depth_m, 0.0, offset), q)
    )
    return offset


def screw_pose(
    cell: Cell, depth_m: float, angle_rad: float, offset: np.ndarray | None = None
) -> np.ndarray:
    """Tool pose on the hole axis at `depth_m`, turned `angle_rad` about the axis, then moved
    by a world-aligned twist `offset` (v; w) about the tool point."""
    T = cell.T_world_tool_at_depth(depth_m)
    T[:3, :3] = T[:3, :3] @ rotation_matrix(np.array([0.0, 0.0, 1.0]) * angle_rad)
    if offset is not None:
        T[:3, 3] += offset[:3]
        T[:3, :3] = rotation_matrix(offset[3:]) @ T[:3, :3]
    return T


def rotation_matrix(rotvec: np.ndarray) -> np.ndarray:
    """3x3 rotation of the rotation vector `rotvec` (Rodrigues)."""
    angle = float(np.linalg.norm(rotvec))
    if angle == 0.0:
        return np.eye(3)
    k = rotvec / angle
    K = np.array([[0, -k[2], k[1]], [k[2], 0, -k[0]], [-k[1], k[0], 0]])
    R: np.ndarray = np.eye(3) + math.sin(angle) * K + (1 - math.cos(angle)) * K @ K
    return R
