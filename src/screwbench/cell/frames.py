"""Frames and poses of the cell: rotations, 4x4 poses, and the transform of a pose error (an
offset, then a tilt about an in-plane axis)."""

from __future__ import annotations

import math

import mujoco
import numpy as np


def rotation(axis: np.ndarray, angle: float) -> np.ndarray:
    """3x3 rotation of `angle` about unit `axis`."""
    quat = np.zeros(4)
    mujoco.mju_axisAngle2Quat(quat, np.asarray(axis, float), angle)
    return quat_matrix(quat)


def quat_matrix(quat: np.ndarray) -> np.ndarray:
    """3x3 rotation of the unit quaternion `quat` (w, x, y, z: MuJoCo's order)."""
    R = np.zeros(9)
    mujoco.mju_quat2Mat(R, np.asarray(quat, float))
    return R.reshape(3, 3)


def pose(R: np.ndarray, p: np.ndarray) -> np.ndarray:
    T = np.eye(4)
    T[:3, :3], T[:3, 3] = R, p
    return T


def error_transform(offset: tuple[float, float], tilt: float, azimuth: float) -> np.ndarray:
    """Lateral offset then a tilt about the in-plane axis at `azimuth` (4x4)."""
    axis = np.array([math.cos(azimuth), math.sin(azimuth), 0.0])
    return pose(rotation(axis, tilt), np.array([offset[0], offset[1], 0.0]))
