"""The Jacobian map between tool-frame increments and joint increments, and the servos'
Cartesian stiffness at the tool (Pinocchio's tool Jacobian, LOCAL frame)."""

from __future__ import annotations

import mujoco
import numpy as np

from screwbench.robots.kinematics import ArmKinematics

_DAMPING_EYE = np.eye(6)
_DAMPING = 1e-6  # the default damping of `joint_increment`, and its term damping^2 I
_DAMPING_DEFAULT = _DAMPING_EYE * _DAMPING**2


def joint_increment(
    kinematics: ArmKinematics,
    q: np.ndarray,
    delta_p_tool: np.ndarray | list[float],
    damping: float = _DAMPING,
) -> np.ndarray:
    """Joint increment that moves the tool by the twist `delta_p_tool` (tool frame).

    Damped least squares with Pinocchio's Jacobian in the LOCAL (tool) frame:
    dq = J^T (J J^T + damping^2 I)^-1 Delta P (Cholesky solve: J J^T + damping^2 I is SPD).
    """
    J = kinematics.tool_jacobian(q, "local")
    A = J @ J.T
    A += _DAMPING_EYE * damping**2 if damping != _DAMPING else _DAMPING_DEFAULT
    mujoco.mju_cholFactor(A, 0.0)
    y = np.empty(6)
    mujoco.mju_cholSolve(y, A, np.asarray(delta_p_tool, dtype=float))
    return J.T @ y


def cartesian_stiffness(kinematics: ArmKinematics, q: np.ndarray, kp: np.ndarray) -> np.ndarray:
    """6x6 stiffness of the joint servos seen at the tool, tool frame: (J Kp^-1 J^T)^-1."""
    J = kinematics.tool_jacobian(q, "local")
    return np.linalg.inv(J @ np.diag(1.0 / kp) @ J.T)
