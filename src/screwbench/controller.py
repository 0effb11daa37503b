"""The insertion controller: Eq. 41 admittance, Eq. 42 screw term, Jacobian map to joints.

Per admittance step T_s (applied in fractions T / T_s every control period T):

    Delta P = K_e (F - F_ref) + B_e (dF/dt - dF_ref/dt)                     (Eq. 41)

in the tool frame, F being the environment's wrench on the peg at the tool point (F_z < 0 is
friction against insertion, so k_z (F_z + 50) > 0 while the push is below 50 N). Axially the
insertion speed is imposed: Delta z = v_a T + min(0, k_z (F_z - F_ref,z) T / T_s), so v_a is the
speed in free motion and in contact up to the bound, and F_ref = -50 N bounds the push (beyond
it the admittance pulls back). This is Eq. 41 with its axial increment capped at v_a T, without
tying the speed v_a to the admittance step.

The screw strategy replaces Delta theta_z by the Eq. 42 term: +dz_i / h on odd motion steps,
-dz_i / h on even ones, dz_i the actual insertion increment and h = r / (r/h) the pitch. A motion
step of the reciprocation lasts `motion_step_m` of insertion depth and the first one half of
that, so the peg swings by +-theta_screw about the angle it entered with: theta_screw =
motion_step / (2 h) and f_screw = v_a / (2 motion_step) = w / (4 theta_screw), the relation of the
paper's Table 3 (w = v_a / h; e.g. 16.98 deg/s, 3.82 deg -> 1.11 Hz).

Units of K_e: the paper's numbers in mm/N and deg/(N m) per admittance step T_s, applied as
K_e (F - F_ref) T / T_s every control period T. Stability: in contact the wall pins the tool,
so a set-point change moves the measured wrench at once through the arm's Cartesian stiffness
K_tcp, and the error obeys e_{k+1} = (I - K_e (T / T_s) K_tcp) e_k. The loop is stable iff the
eigenvalues of K_e (T / T_s) K_tcp lie in (0, 2), free of oscillation below 1 (`loop_gain`;
the derivation and the choice of T_s are in docs/controller.md).
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import mujoco
import numpy as np

from screwbench.errors import ConfigError
from screwbench.kinematics import ArmKinematics


@dataclass(frozen=True)
class AdmittanceGains:
    """Eq. 41 in SI, per admittance step T_s (see `per_period` for one control period).

    Attributes:
        stiffness: K_e diagonal (m/N x3, rad/(N m) x3).
        damping: B_e diagonal (K_e units times s).
        reference_wrench: F_ref (N x3, N m x3), tool frame.
        period_s: control period T.
        insertion_speed_m_s: v_a, the cap on |Delta z| / T.
        step_s: the admittance step T_s that K_e refers to: each control period applies
            K_e (F - F_ref) T / T_s, i.e. K_e / T_s is a velocity admittance.
    """

    stiffness: np.ndarray
    damping: np.ndarray
    reference_wrench: np.ndarray
    period_s: float
    insertion_speed_m_s: float
    step_s: float

    @classmethod
    def from_paper_units(
        cls,
        stiffness_mm_deg: tuple[float, ...],
        damping_mm_deg: tuple[float, ...],
        reference_wrench: tuple[float, ...],
        period_s: float,
        insertion_speed_m_s: float,
        step_s: float,
    ) -> AdmittanceGains:
        """Gains from mm/N and deg/(N m) per admittance step (the paper's numbers) to SI."""
        scale = np.array([1e-3] * 3 + [math.radians(1.0)] * 3)
        return cls(
            np.asarray(stiffness_mm_deg, float) * scale,
            np.asarray(damping_mm_deg, float) * scale,
            np.asarray(reference_wrench, float),
            period_s,
            insertion_speed_m_s,
            step_s,
        )

    @property
    def per_period(self) -> np.ndarray:
        """K_e T / T_s: the compliance applied each control period (m/N, rad/(N m))."""
        return self.stiffness * (self.period_s / self.step_s)


class ScrewTerm:
    """Eq. 42: alternating rotation about the peg axis, proportional to the insertion increment.

    Args:
        r_over_h: screw parameter k = r / h (> 0).
        radius_m: peg radius r.
        motion_step_m: insertion depth of one motion step (half a reciprocation cycle). The
            first step is half as long, so the rotation swings symmetrically about the entry
            angle by +-theta_screw = motion_step_m / (2 h).
    """

    def __init__(self, r_over_h: float, radius_m: float, motion_step_m: float) -> None:
        if not r_over_h > 0:
            raise ConfigError("controller.r_over_h", "must be > 0 for the screw term")
        if not motion_step_m > 0:
            raise ConfigError("controller.motion_step_mm", "must be > 0")
        self.pitch_m = radius_m / r_over_h
        self.motion_step_m = motion_step_m
        self.step_index = 1  # i of Eq. 42, 1-based: odd steps turn +, even steps turn -
        self.progress_m = 0.5 * motion_step_m  # insertion done in the current motion step

    @property
    def sign(self) -> float:
        return 1.0 if self.step_index % 2 == 1 else -1.0

    def rotation(self, dz_m: float) -> float:
        """Delta theta_z (rad) for an actual insertion increment `dz_m`.

        An increment that crosses the end of a motion step is split: the part inside the step
        turns with its sign, the rest with the next step's.
        """
        remaining, dtheta = abs(dz_m), 0.0
        direction = 1.0 if dz_m >= 0 else -1.0
        while remaining > 0.0:
            part = min(remaining, self.motion_step_m - self.progress_m)
            dtheta += self.sign * direction * part / self.pitch_m
            self.progress_m += part
            remaining -= part
            if self.progress_m >= self.motion_step_m - 1e-15:
                self.step_index += 1
                self.progress_m = 0.0
        return dtheta


class InsertionController:
    """Eq. 41 (+ Eq. 42 when `screw` is given) as a per-period increment of the tool pose."""

    def __init__(self, gains: AdmittanceGains, screw: ScrewTerm | None = None) -> None:
        self.gains = gains
        self.screw = screw
        self.previous_error: np.ndarray | None = None
        self.per_period = gains.per_period
        self.has_damping = bool(np.any(gains.damping))

    def step(self, wrench_tool: np.ndarray, dz_actual_m: float) -> np.ndarray:
        """Delta P (dx, dy, dz in m; dthx, dthy, dthz in rad), tool frame.

        Args:
            wrench_tool: environment's wrench on the peg at the tool point (N, N m).
            dz_actual_m: insertion achieved during the last period (for Eq. 42).
        """
        g = self.gains
        error = wrench_tool - g.reference_wrench
        delta = self.per_period * error  # K_e (F - F_ref) T / T_s
        if self.has_damping:  # + B_e (dF/dt) T / T_s, dF/dt from the last two periods
            if self.previous_error is not None:
                delta += g.damping * (error - self.previous_error) / g.step_s
            self.previous_error = error
        # Axial: v_a is imposed, Eq. 41 only bounds the push (F_z below F_ref pulls back).
        delta[2] = g.insertion_speed_m_s * g.period_s + min(delta[2], 0.0)
        if self.screw is not None:
            delta[5] = self.screw.rotation(dz_actual_m)
        return delta


def joint_increment(
    kinematics: ArmKinematics, q: np.ndarray, delta_p_tool: np.ndarray, damping: float = 1e-6
) -> np.ndarray:
    """Joint increment that moves the tool by the twist `delta_p_tool` (tool frame).

    Damped least squares with Pinocchio's Jacobian in the LOCAL (tool) frame:
    dq = J^T (J J^T + damping^2 I)^-1 Delta P (Cholesky solve: J J^T + damping^2 I is SPD).
    """
    J = kinematics.tool_jacobian(q, "local")
    A = J @ J.T
    A += _DAMPING_EYE * damping**2
    mujoco.mju_cholFactor(A, 0.0)
    y = np.empty(6)
    mujoco.mju_cholSolve(y, A, np.ascontiguousarray(delta_p_tool, dtype=float))
    return J.T @ y


_DAMPING_EYE = np.eye(6)


def cartesian_stiffness(kinematics: ArmKinematics, q: np.ndarray, kp: np.ndarray) -> np.ndarray:
    """6x6 stiffness of the joint servos seen at the tool, tool frame: (J Kp^-1 J^T)^-1."""
    J = kinematics.tool_jacobian(q, "local")
    return np.linalg.inv(J @ np.diag(1.0 / kp) @ J.T)


def loop_gain(gains: AdmittanceGains, stiffness_tool: np.ndarray) -> np.ndarray:
    """Eigenvalues of (K_e T / T_s) K_tcp (real, >= 0): stable iff all < 2, monotone if < 1."""
    root = np.sqrt(gains.per_period)
    return np.sort(np.linalg.eigvalsh(root[:, None] * stiffness_tool * root[None, :]))
